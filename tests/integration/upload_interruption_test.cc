// Uploads that do not end cleanly leave nothing behind (demonstration.proto:
// "a cancelled or failed upload leaves nothing behind").

#include <signal.h>

#include <algorithm>
#include <fstream>
#include <thread>

#include "tests/integration/integration_fixture.h"
#include "tests/integration/tcp_relay.h"
#include "tests/support/build_paths.h"

namespace sightline::integration {
namespace {

using testing::CliProgram;

class UploadInterruption : public ServerTest {
 protected:
  // The server has finished the UploadDemonstration call with this code
  // (its one "rpc" log line per call).
  bool ServerLoggedUpload(const std::string& code, Seconds timeout = Seconds(30)) {
    return server().WaitForLog(
        {"\"event\":\"rpc\"", "\"method\":\"UploadDemonstration\"", "\"code\":\"" + code + "\""},
        timeout);
  }

  // The codes of the UploadDemonstration calls the server has finished, once
  // there are `count` of them (bounded wait).
  std::vector<std::string> UploadCodes(std::size_t count, Seconds timeout = Seconds(30)) {
    std::vector<std::string> codes;
    PollUntil(
        [&] {
          codes.clear();
          for (const auto& line : server().LogLines("rpc")) {
            const auto record = nlohmann::json::parse(line);
            if (record.value("method", "") == "UploadDemonstration")
              codes.push_back(record.value("code", ""));
          }
          return codes.size() >= count;
        },
        timeout);
    return codes;
  }
};

TEST_F(UploadInterruption, StreamCancelledAfterHeaderAndBatchesStoresNothing) {
  // Big batches: HTTP/2 flow control only lets Write() return once the
  // server has read most of them, so the server really is mid-upload.
  const formats::DemonstrationUpload scene = SyntheticScene("cancelled_upload", 64 * 12, 100);
  const auto messages = UploadMessages(scene);
  ASSERT_EQ(messages.size(), 13u);

  grpc::ClientContext context;
  SetDeadline(context);
  v1::Demonstration response;
  auto writer = demos().UploadDemonstration(&context, &response);
  for (std::size_t i = 0; i + 1 < messages.size(); ++i) {
    ASSERT_TRUE(writer->Write(messages[i])) << "message " << i;
  }
  context.TryCancel();
  const grpc::Status status = writer->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED) << StatusText(status);

  // The server ends the call without storing: CANCELLED, or, had the cancel
  // overtaken even the header, "header: the stream ended before its header".
  const std::vector<std::string> codes = UploadCodes(1);
  ASSERT_EQ(codes.size(), 1u) << server().LogText();
  EXPECT_TRUE(codes[0] == "CANCELLED" || codes[0] == "INVALID_ARGUMENT") << codes[0];
  EXPECT_TRUE(ListDemonstrations("cancelled_upload").empty());
  EXPECT_TRUE(ListDemonstrations().empty());
  EXPECT_TRUE(server().LogLines("demonstration.stored").empty()) << server().LogText();

  // The category is not blocked: the whole upload now goes through.
  const v1::Demonstration stored = UploadOrDie(scene);
  EXPECT_EQ(stored.snapshot_count(), 64 * 12);
  EXPECT_EQ(ListDemonstrations("cancelled_upload").size(), 1u);
}

TEST_F(UploadInterruption, AnUploadStalledPastMaxCallSecondsIsDeadlineExceededAndStoresNothing) {
  StopServer();
  StartServer({"--max-call-seconds", "1"});
  const auto messages = UploadMessages(SyntheticScene("stalled_upload", 4, 3));
  ASSERT_GE(messages.size(), 2u);

  grpc::ClientContext context;
  SetDeadline(context);  // the client's own deadline is far longer than the server's cap
  v1::Demonstration response;
  auto writer = demos().UploadDemonstration(&context, &response);
  ASSERT_TRUE(writer->Write(messages[0]));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  for (std::size_t i = 1; i < messages.size(); ++i) writer->Write(messages[i]);
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << StatusText(status);
  EXPECT_NE(status.error_message().find("--max-call-seconds 1"), std::string::npos)
      << status.error_message();
  EXPECT_TRUE(ListDemonstrations("stalled_upload").empty());
  // A prompt upload of the same scene goes through.
  EXPECT_EQ(UploadOrDie(SyntheticScene("stalled_upload", 4, 3)).snapshot_count(), 4);
}

TEST_F(UploadInterruption, ManyUploadsCancelledRightAfterTheirLastBatchNeverStoreAnything) {
  // The server cannot tell a cancelled stream from a finished one by Read()
  // alone; it must notice the cancellation however the race falls: before
  // the header arrived, between batches, or with every batch read and the
  // handler waiting for the end of the stream.
  constexpr int kUploads = 60;
  const auto messages = UploadMessages(SyntheticScene("racing_cancel", 8, 3), 4);
  for (int i = 0; i < kUploads; ++i) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::Demonstration response;
    auto writer = demos().UploadDemonstration(&context, &response);
    for (const auto& message : messages) writer->Write(message);
    // Every other time a unary round trip on the same connection first: its
    // frames queue behind the upload's, so the server has the whole upload
    // by the time it answers.
    if (i % 2 == 1) ListDemonstrations("racing_cancel");
    context.TryCancel();
    EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  // Once the server has exited gracefully, every handler has finished.
  StopServer();
  for (const auto& line : server().LogLines("rpc")) {
    if (line.find("\"method\":\"UploadDemonstration\"") != std::string::npos) {
      EXPECT_EQ(line.find("\"code\":\"OK\""), std::string::npos) << line;
    }
  }
  EXPECT_TRUE(server().LogLines("demonstration.stored").empty()) << server().LogText();
  StartServer();
  EXPECT_TRUE(ListDemonstrations("racing_cancel").empty());
}

TEST_F(UploadInterruption, HeaderSnapshotCountOtherThanTheStreamIsAbortedAndStoresNothing) {
  formats::DemonstrationUpload scene = SyntheticScene("counted", 10, 3);
  for (const int announced : {7, 13}) {
    scene.header.set_snapshot_count(announced);
    v1::Demonstration response;
    const grpc::Status status = Upload(UploadMessages(scene, 4), &response);
    EXPECT_RPC_ERROR(status, grpc::StatusCode::ABORTED, "snapshots: ");
    EXPECT_NE(status.error_message().find("announced " + std::to_string(announced)),
              std::string::npos)
        << status.error_message();
    EXPECT_NE(status.error_message().find("nothing stored"), std::string::npos)
        << status.error_message();
  }
  EXPECT_TRUE(ListDemonstrations("counted").empty());

  scene.header.set_snapshot_count(10);
  EXPECT_EQ(UploadOrDie(scene).snapshot_count(), 10);
  EXPECT_EQ(ListDemonstrations("counted").size(), 1u);
}

TEST_F(UploadInterruption, BadSnapshotInALaterBatchFailsTheWholeUploadNamingIt) {
  formats::DemonstrationUpload scene = SyntheticScene("late_error", 200, 3);
  scene.snapshots[130].mutable_objects(2)->mutable_pose()->mutable_position()->set_y(
      std::numeric_limits<double>::quiet_NaN());
  v1::Demonstration response;
  EXPECT_RPC_ERROR(Upload(UploadMessages(scene), &response), grpc::StatusCode::INVALID_ARGUMENT,
                   "snapshots[130].objects[2].pose.position: ");

  // A stream that does not start with its header, and one that repeats it.
  std::vector<v1::UploadDemonstrationRequest> headless =
      UploadMessages(SyntheticScene("late_error", 5, 3));
  headless.erase(headless.begin());
  EXPECT_RPC_ERROR(Upload(headless, &response), grpc::StatusCode::INVALID_ARGUMENT, "header: ");
  std::vector<v1::UploadDemonstrationRequest> twice =
      UploadMessages(SyntheticScene("late_error", 5, 3));
  twice.push_back(twice.front());
  EXPECT_RPC_ERROR(Upload(twice, &response), grpc::StatusCode::INVALID_ARGUMENT, "header: ");
  // A header alone: no snapshots.
  EXPECT_RPC_ERROR(Upload({twice.front()}, &response), grpc::StatusCode::INVALID_ARGUMENT,
                   "snapshots: ");

  EXPECT_TRUE(ListDemonstrations().empty());
}

TEST_F(UploadInterruption, CliKilledMidUploadOfABigFileStoresNothingOfTheInterruptedCategory) {
  // Two categories, uploaded in order: a small one, whose line on stdout
  // tells that it is stored, then a big one (about 12 MB on the wire).
  const formats::DemonstrationUpload small = SyntheticScene("small_first", 5, 3);
  const formats::DemonstrationUpload big = SyntheticScene("big_second", 10000, 20);
  const auto file = dir() / "big.json";
  std::ofstream(file, std::ios::binary) << formats::WriteDemonstrationJson({small, big});

  // The CLI talks through a relay that counts its bytes, so the test knows
  // when the big stream is well under way.
  TcpRelay relay(server().port());
  const auto out = dir() / "killed-cli.out";
  ChildProcess cli({CliProgram(), "--server", "127.0.0.1:" + std::to_string(relay.port()), "upload",
                    file.string()},
                   out, dir() / "killed-cli.err");
  ASSERT_TRUE(PollUntil([&] { return ReadFileText(out).find("small_first") != std::string::npos; },
                        kJobTimeout, std::chrono::milliseconds(2)))
      << "the CLI never uploaded the small category: " << ReadFileText(dir() / "killed-cli.err");
  const std::uint64_t before_big = relay.client_bytes();
  ASSERT_TRUE(PollUntil([&] { return relay.client_bytes() > before_big + 2'000'000; }, kJobTimeout,
                        std::chrono::milliseconds(1)));
  const ExitStatus killed = cli.Kill();
  EXPECT_EQ(killed.signal, SIGKILL) << Describe(killed) << " (the upload ended before the kill)";

  ASSERT_TRUE(ServerLoggedUpload("CANCELLED")) << server().LogText();
  const auto stored = ListDemonstrations();
  ASSERT_EQ(stored.size(), 1u);
  EXPECT_EQ(stored[0].category(), "small_first");
  EXPECT_TRUE(ListDemonstrations("big_second").empty());
  EXPECT_EQ(server().LogLines("demonstration.stored").size(), 1u) << server().LogText();
}

}  // namespace
}  // namespace sightline::integration
