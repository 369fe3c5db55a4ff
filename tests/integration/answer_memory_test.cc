// What a large answer costs the server's memory: a demonstration with its
// snapshots read over HTTP/JSON, whose JSON is larger than the message, and
// over gRPC beside it. Measured optimized only (under ASan the allocator's
// own figures swamp it): scripts/test runs it in the optimized pass.

#include <gtest/gtest.h>
#include <httplib.h>  // after Eigen-using headers: resolv.h defines _res

#include <string>

#include "sightline/v1/demonstration.grpc.pb.h"
#include "tests/integration/integration_fixture.h"
#include "tests/integration/peak_memory.h"
#include "tests/support/sanitizers.h"

namespace sightline::integration {
namespace {

class AnswerMemory : public ServerTest {};

TEST_F(AnswerMemory, AnHttpAnswerCostsASmallMultipleOfItsSizeMoreThanOverGrpc) {
  if (testing::kUnderAsan) GTEST_SKIP() << "memory figures mean nothing under ASan";
  StopServer();
  StartServer({"--http-listen", "127.0.0.1:0"});
  const v1::Demonstration stored = UploadOrDie(SyntheticScene("large", 20'000, 10));
  // Each answer from a server of its own: memory one call freed is reused
  // by the next without raising the peak.
  const auto fresh_server = [&] {
    Disconnect();
    StopServer();
    StartServer({"--http-listen", "127.0.0.1:0"});
    ResetPeakRss(server().pid());
    return server().pid();
  };

  // Over gRPC: the message, serialized, and gRPC's buffers.
  pid_t pid = fresh_server();
  const double grpc_before = PeakRssMib(pid);
  size_t grpc_bytes = 0;
  {
    grpc::ChannelArguments arguments;
    arguments.SetMaxReceiveMessageSize(-1);
    auto demos = v1::DemonstrationService::NewStub(grpc::CreateCustomChannel(
        server().address(), grpc::InsecureChannelCredentials(), arguments));
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetDemonstrationRequest request;
    request.set_id(stored.id());
    request.set_include_snapshots(true);
    v1::Demonstration whole;
    ASSERT_TRUE(demos->GetDemonstration(&context, request, &whole).ok());
    ASSERT_EQ(whole.snapshots_size(), 20'000);
    grpc_bytes = whole.ByteSizeLong();
  }
  const double grpc_peak = PeakRssMib(pid) - grpc_before;

  // Over HTTP: the same, and the JSON, 2 to 3 times the size of the message.
  pid = fresh_server();
  const double http_before = PeakRssMib(pid);
  httplib::Client web("127.0.0.1", server().http_port());
  web.set_read_timeout(std::chrono::seconds(120));
  const auto answer =
      web.Post("/v1/DemonstrationService/GetDemonstration",
               "{\"id\":\"" + stored.id() + "\",\"includeSnapshots\":true}", "application/json");
  ASSERT_TRUE(answer);
  ASSERT_EQ(answer->status, 200) << answer->body.substr(0, 300);
  const double json_mib = answer->body.size() / 1048576.0;
  EXPECT_GT(answer->body.size(), 2 * grpc_bytes) << "the JSON is not what this test thinks";
  EXPECT_NE(answer->body.rfind("]"), std::string::npos);
  const double http_peak = PeakRssMib(pid) - http_before;
  RecordProperty("grpc_peak_mib", std::to_string(grpc_peak));
  RecordProperty("http_peak_mib", std::to_string(http_peak));
  RecordProperty("json_mib", std::to_string(json_mib));
  // Over HTTP the gateway holds the answer it got and the message parsed
  // from it besides what gRPC needs (measured: 1.7 times the JSON's size);
  // holding the JSON whole, as protobuf's printer writes it, cost 38 times
  // the JSON's size more.
  EXPECT_LT(http_peak, grpc_peak + 3 * json_mib)
      << "over HTTP " << http_peak << " MiB, over gRPC " << grpc_peak << " MiB, JSON " << json_mib
      << " MiB";
}

}  // namespace
}  // namespace sightline::integration
