// Learning jobs have a bound: a category too large for the learning memory
// limit is refused before any stage starts, and a job running without a
// limit stops within a second of CancelJob or SIGTERM, whatever stage it is
// in, and gives its memory back.
//
// What was tried: 30 snapshots of a 1000-object scene (a 4 MB upload,
// within every upload limit) learned with the default options, which
// before these bounds grew the server by gigabytes in the test-set stage,
// ignored CancelJob and outlived SIGTERM's grace.

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <string>

#include "tests/integration/integration_fixture.h"
#include "tests/support/sanitizers.h"

namespace sightline::integration {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kObjects = 1000;
constexpr int kSnapshots = 30;

// A field of /proc/<pid>/status in MB ("VmRSS", "VmHWM").
double ProcessMb(pid_t pid, const std::string& field) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.starts_with(field + ":")) return std::stod(line.substr(field.size() + 1)) / 1024.0;
  }
  return -1.0;
}

class LearningBounds : public ServerTest {
 protected:
  // The hostile category, and a default (optimized) Learn of it.
  v1::Job StartHugeJob() {
    UploadOrDie(SyntheticScene("crowd", kSnapshots, kObjects));
    grpc::ClientContext context;
    SetDeadline(context);
    v1::LearnRequest learn;
    learn.set_category("crowd");
    v1::Job job;
    EXPECT_TRUE(models().Learn(&context, learn, &job).ok());
    return job;
  }

  // Running, and learning: the job's memory has grown by `grown_mb`.
  void WaitUntilLearningHard(const v1::Job& job, double before_mb, double grown_mb) {
    ASSERT_TRUE(PollUntil(
        [&] {
          return GetJob(job.id()).progress().stage() == "test set" &&
                 ProcessMb(server().pid(), "VmRSS") > before_mb + grown_mb;
        },
        kJobTimeout))
        << GetJob(job.id()).ShortDebugString();
  }
};

TEST_F(LearningBounds, AThousandObjectCategoryIsRefusedUpFrontNamingTheLimit) {
  const double peak_before = ProcessMb(server().pid(), "VmHWM");
  const v1::Job job = WatchToEnd(StartHugeJob().id());
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED) << job.ShortDebugString();
  EXPECT_EQ(job.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(job.error_message().find("--learn-memory-mb"), std::string::npos)
      << job.error_message();
  EXPECT_NE(job.error_message().find("1000 objects in 30 snapshots"), std::string::npos)
      << job.error_message();
  // Refused from the estimate, not after trying: the server's peak barely moved.
  EXPECT_LT(ProcessMb(server().pid(), "VmHWM") - peak_before, 300.0);
  // And the queue moves on.
  UploadExamples();
  EXPECT_EQ(LearnAndWait("coffee_corner", v1::TOPOLOGY_STRATEGY_STAR).state(),
            v1::JOB_STATE_SUCCEEDED);
}

TEST_F(LearningBounds, WithoutALimitCancelStopsTheJobWithinASecondAndFreesItsMemory) {
  StopServer();
  StartServer({"--learn-memory-mb", "0"});
  const double before_mb = ProcessMb(server().pid(), "VmRSS");
  const v1::Job job = StartHugeJob();
  WaitUntilLearningHard(job, before_mb, 300.0);

  grpc::ClientContext context;
  SetDeadline(context);
  v1::CancelJobRequest cancel;
  cancel.set_id(job.id());
  v1::Job cancelled;
  const auto asked = Clock::now();
  ASSERT_TRUE(models().CancelJob(&context, cancel, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::JOB_STATE_CANCELLED);
  ASSERT_TRUE(server().WaitForLog({"job.stopped", job.id()}, Seconds(30))) << server().LogText();
  const Seconds stopped = Clock::now() - asked;
  // The promise to the user is a second; the log poll adds its own interval.
  EXPECT_LT(stopped.count(), 1.0) << "the job stopped " << stopped.count() << " s after CancelJob";
  // Given back once the worker has unwound.
  if (!testing::kUnderAsan) {
    EXPECT_TRUE(PollUntil([&] { return ProcessMb(server().pid(), "VmRSS") < before_mb + 150.0; },
                          Seconds(1)))
        << ProcessMb(server().pid(), "VmRSS") << " MB, peak " << ProcessMb(server().pid(), "VmHWM")
        << " MB, before " << before_mb << " MB";
  }
  EXPECT_EQ(GetJob(job.id()).state(), v1::JOB_STATE_CANCELLED);
  UploadExamples();
  EXPECT_EQ(LearnAndWait("coffee_corner", v1::TOPOLOGY_STRATEGY_STAR).state(),
            v1::JOB_STATE_SUCCEEDED);
}

TEST_F(LearningBounds, WithoutALimitSigtermDuringTheJobEndsTheServerWithinItsGrace) {
  StopServer();
  StartServer({"--learn-memory-mb", "0"});
  const double before_mb = ProcessMb(server().pid(), "VmRSS");
  const v1::Job job = StartHugeJob();
  WaitUntilLearningHard(job, before_mb, 300.0);
  Disconnect();
  const auto signalled = Clock::now();
  const auto exited = server().Terminate(kExitTimeout);
  const Seconds took = Clock::now() - signalled;
  ASSERT_TRUE(exited.has_value()) << "still running after SIGTERM; log:\n" << server().LogText();
  EXPECT_EQ(*exited, ExitStatus::Code(0)) << Describe(*exited) << "\n" << server().LogText();
  EXPECT_LT(took.count(), kShutdownGrace.count()) << server().LogText();
  EXPECT_TRUE(server().WaitForLog({"job.stopped", job.id()}, Seconds(1))) << server().LogText();
  StartServer();
}

}  // namespace
}  // namespace sightline::integration
