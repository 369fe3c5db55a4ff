// Work a namespace may queue and streams a client may hold, each under a
// cap of its own that a refusal names, and idle watches ended and renewed.
// Tried: Learn past --max-queued-jobs, WatchJob past --max-watches while an
// upload still finds its stream, and watches of a job that waits in the
// queue, from the fixture and from the real CLI.

#include <gtest/gtest.h>

#include <future>
#include <memory>
#include <thread>

#include "tests/integration/integration_fixture.h"

namespace sightline::integration {
namespace {

class Quotas : public ServerTest {
 protected:
  grpc::Status Learn(const std::string& category, v1::Job* job) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::LearnRequest request;
    request.set_category(category);
    return models().Learn(&context, request, job);
  }

  void Cancel(const std::string& id) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::CancelJobRequest request;
    request.set_id(id);
    v1::Job cancelled;
    ASSERT_TRUE(models().CancelJob(&context, request, &cancelled).ok());
  }

  // A WatchJob stream that has read its first update.
  struct Watch {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReader<v1::Job>> reader;
    v1::Job first;
  };
  std::unique_ptr<Watch> OpenWatch(const std::string& id) {
    auto watch = std::make_unique<Watch>();
    SetDeadline(watch->context);
    v1::WatchJobRequest request;
    request.set_id(id);
    watch->reader = models().WatchJob(&watch->context, request);
    watch->reader->Read(&watch->first);
    return watch;
  }
};

TEST_F(Quotas, QueuedJobsAndWatchesHaveCapsOfTheirOwnAndIdleWatchesAreWatchedAgain) {
  StopServer();
  StartServer({"--max-queued-jobs", "2", "--max-watches", "2", "--max-streams", "1",
               "--watch-idle-seconds", "1"});
  // The slow job holds the only learning worker, so the others wait.
  UploadOrDie(SyntheticScene("slow_category", 3000, 15));
  UploadOrDie(SyntheticScene("small", 20, 3));
  v1::Job slow, queued, refused_job;
  ASSERT_TRUE(Learn("slow_category", &slow).ok());
  ASSERT_TRUE(Learn("small", &queued).ok());
  const grpc::Status refused = Learn("small", &refused_job);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << StatusText(refused);
  EXPECT_NE(refused.error_message().find("2 learning jobs queued or running"), std::string::npos)
      << refused.error_message();
  EXPECT_NE(refused.error_message().find("(--max-queued-jobs)"), std::string::npos)
      << refused.error_message();

  // Two watches take every watch place but not the upload's stream.
  std::vector<std::unique_ptr<Watch>> watches;
  for (int i = 0; i < 2; ++i) watches.push_back(OpenWatch(queued.id()));
  for (const auto& watch : watches) EXPECT_EQ(watch->first.state(), v1::JOB_STATE_QUEUED);
  const auto third = OpenWatch(queued.id());
  const grpc::Status third_status = third->reader->Finish();
  EXPECT_EQ(third_status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << StatusText(third_status);
  EXPECT_NE(third_status.error_message().find("(--max-watches)"), std::string::npos)
      << third_status.error_message();
  UploadOrDie(SyntheticScene("uploaded_while_watched", 5, 3));

  // A job waiting in the queue does not change: its watches end, telling
  // the client to watch again.
  for (const auto& watch : watches) {
    v1::Job update;
    while (watch->reader->Read(&update)) {
    }
    const grpc::Status ended = watch->reader->Finish();
    EXPECT_EQ(ended.error_code(), grpc::StatusCode::UNAVAILABLE) << StatusText(ended);
    EXPECT_NE(ended.error_message().find("(--watch-idle-seconds); watch again"), std::string::npos)
        << ended.error_message();
  }

  // The CLI watches again each time and sees its job to the end, which
  // comes once the slow job is cancelled.
  Cancel(queued.id());
  auto learn = std::async(std::launch::async, [&] { return Cli({"learn", "small"}); });
  std::this_thread::sleep_for(std::chrono::seconds(3));
  Cancel(slow.id());
  const CliResult learned = learn.get();
  EXPECT_EQ(learned.code(), 0) << learned.out << learned.err;
  EXPECT_NE(learned.out.find("small"), std::string::npos) << learned.out;
}

}  // namespace
}  // namespace sightline::integration
