// What a hostile client can try against the real sightlined, without a
// token where the attack needs none: decompression bombs and unbounded
// chunked bodies (the server's peak memory, read from /proc, must stay
// flat), slow and idle connections, stalled and too many streams (health
// checks and a unary Recognize must still answer within a second while the
// attack runs), a web page in the user's browser (cross-site POSTs,
// DNS rebinding), and request smuggling (heads and chunked bodies a strict
// proxy would frame differently from a lenient parser).
#include <arpa/inet.h>
#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <zlib.h>

#include <charconv>
#include <csignal>
#include <fstream>
#include <future>
#include <regex>
#include <thread>

#include "sightline/v1/demonstration.grpc.pb.h"
#include "sightline/v1/recognition.grpc.pb.h"
#include "tests/integration/integration_fixture.h"
#include "tests/integration/peak_memory.h"

namespace sightline::integration {
namespace {

using Clock = std::chrono::steady_clock;

constexpr Seconds kPromptly{1};  // what health checks and Recognize must meet under attack

// `megabytes` of zeros, gzip-compressed (about a thousandth of the size).
std::string GzipOfZeros(size_t megabytes) {
  z_stream z{};
  EXPECT_EQ(deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY), Z_OK);
  const std::string zeros(1 << 20, '\0');
  std::string out;
  char buffer[1 << 16];
  for (size_t i = 0; i < megabytes; ++i) {
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(zeros.data()));
    z.avail_in = static_cast<uInt>(zeros.size());
    const int flush = i + 1 == megabytes ? Z_FINISH : Z_NO_FLUSH;
    do {
      z.next_out = reinterpret_cast<Bytef*>(buffer);
      z.avail_out = sizeof buffer;
      deflate(&z, flush);
      out.append(buffer, sizeof buffer - z.avail_out);
    } while (z.avail_out == 0);
  }
  deflateEnd(&z);
  return out;
}

// A TCP connection to the HTTP port that sends exactly what the test says.
class RawConnection {
 public:
  explicit RawConnection(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
    fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK);
  }
  ~RawConnection() { ::close(fd_); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool connected() const { return connected_; }

  // Sends nothing more: the server reads the end of the stream after what
  // was sent, and need not wait for more.
  void FinishSending() { ::shutdown(fd_, SHUT_WR); }

  // False once the server closed, or if it stopped reading for `timeout`.
  bool Send(std::string_view bytes, Seconds timeout = Seconds(5)) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    while (!bytes.empty()) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n > 0) {
        bytes.remove_prefix(static_cast<size_t>(n));
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) return false;
      if (!Wait(POLLOUT, until)) return false;
    }
    return true;
  }

  // What arrives until the server closes or `timeout` passes; `closed`
  // tells which.
  std::string Receive(Seconds timeout, bool* closed = nullptr) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    std::string text;
    char buffer[4096];
    while (true) {
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n > 0) {
        text.append(buffer, static_cast<size_t>(n));
        continue;
      }
      if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) {
        if (closed != nullptr) *closed = true;
        return text;
      }
      if (!Wait(POLLIN, until)) {
        if (closed != nullptr) *closed = false;
        return text;
      }
    }
  }

 private:
  bool Wait(short events, Clock::time_point until) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd_, events, 0};
    return ::poll(&p, 1, static_cast<int>(left.count())) > 0;
  }

  int fd_ = -1;
  bool connected_ = false;
};

class HostileClient : public ::testing::Test {
 protected:
  void SetUp() override { std::signal(SIGPIPE, SIG_IGN); }

  // The server as a user starts it, with the HTTP port, two serving
  // threads (the issue's machine) and `extra` flags.
  void Start(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {
        "--http-listen", "127.0.0.1:0", "--threads", "2", "--shutdown-grace", "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto auth_flag = std::find(args.begin(), args.end(), "--auth");
    auth_ = auth_flag != args.end() && auth_flag + 1 != args.end() && auth_flag[1] == "on";
    server_ = std::make_unique<ServerProcess>(ServerProcess::Options{
        .dir = dir_.path(), .db_path = dir_.path() / "s.db", .extra_args = args});
    ASSERT_GT(server_->http_port(), 0) << server_->LogText();
    channel_ = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  }

  int http_port() const { return server_->http_port(); }

  // GET /healthz answers 200 within kPromptly.
  ::testing::AssertionResult HealthIsPrompt() {
    httplib::Client client("127.0.0.1", http_port());
    client.set_connection_timeout(kPromptly);
    client.set_read_timeout(kPromptly);
    client.set_write_timeout(kPromptly);
    const auto start = Clock::now();
    const auto answer = client.Get("/healthz");
    const Seconds took = Clock::now() - start;
    if (!answer) return ::testing::AssertionFailure() << "/healthz: no answer within 1 s";
    if (answer->status != 200)
      return ::testing::AssertionFailure() << "/healthz: HTTP " << answer->status;
    if (took > kPromptly) return ::testing::AssertionFailure() << "/healthz took " << took.count();
    return ::testing::AssertionSuccess();
  }

  // A unary gRPC Recognize answers within kPromptly (with auth on, that
  // it needs a token: the fixture's client has none).
  ::testing::AssertionResult RecognizeIsPrompt() {
    auto stub = v1::RecognitionService::NewStub(channel_);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::duration_cast<std::chrono::milliseconds>(kPromptly));
    v1::RecognizeRequest request;
    *request.add_objects() = Object("Cup", "c1", 0, 0, 0);
    v1::RecognizeResponse response;
    const grpc::Status status = stub->Recognize(&context, request, &response);
    const auto expected = auth_ ? grpc::StatusCode::UNAUTHENTICATED : grpc::StatusCode::OK;
    if (status.error_code() != expected)
      return ::testing::AssertionFailure() << "Recognize: " << StatusText(status);
    return ::testing::AssertionSuccess();
  }

  void ExpectServingPromptly(const char* during) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(HealthIsPrompt()) << during;
      EXPECT_TRUE(RecognizeIsPrompt()) << during;
    }
  }

  void TearDown() override {
    if (!server_) return;
    EXPECT_TRUE(server_->running()) << "the server died; its log:\n" << server_->LogText();
    if (::testing::Test::HasFailure()) std::cerr << server_->LogText();
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  std::shared_ptr<grpc::Channel> channel_;
  bool auth_ = false;
};

std::string PostHead(int port, const std::string& path, const std::string& headers) {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n" +
         headers + "\r\n";
}

// Item 1, HTTP: a 256 MB body gzip-compressed to a quarter MB, four at once
// without a token, against a 1 MB limit.
TEST_F(HostileClient, GzipBodiesAreRefusedOnceTheirDecodedSizePassesTheLimit) {
  Start({"--max-message-mb", "1", "--auth", "on"});
  const std::string bomb = GzipOfZeros(256);
  ASSERT_LT(bomb.size(), 1u << 20);
  ResetPeakRss(server_->pid());
  const double before = PeakRssMib(server_->pid());
  std::vector<std::future<httplib::Result>> calls;
  for (int i = 0; i < 4; ++i) {
    calls.push_back(std::async(std::launch::async, [&] {
      httplib::Client client("127.0.0.1", http_port());
      client.set_read_timeout(std::chrono::seconds(60));
      return client.Post("/v1/RecognitionService/Recognize", {{"Content-Encoding", "gzip"}}, bomb,
                         "application/json");
    }));
  }
  for (auto& call : calls) {
    const httplib::Result answer = call.get();
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, 413) << answer->body;
    EXPECT_NE(answer->body.find("--max-message-mb"), std::string::npos) << answer->body;
    EXPECT_NE(answer->body.find("RESOURCE_EXHAUSTED"), std::string::npos) << answer->body;
  }
  EXPECT_LT(PeakRssMib(server_->pid()) - before, 64) << "the server inflated the bodies";
  ExpectServingPromptly("after the bombs");
}

// Item 1, gRPC: a 128 MB request compressed by the client (grpc-encoding:
// gzip) against a 4 MB limit is refused before it is inflated.
TEST_F(HostileClient, CompressedGrpcRequestsAreRefusedWithoutInflating) {
  Start({"--max-message-mb", "4"});
  grpc::ChannelArguments arguments;
  arguments.SetCompressionAlgorithm(GRPC_COMPRESS_GZIP);
  arguments.SetMaxSendMessageSize(-1);
  auto compressing = v1::RecognitionService::NewStub(
      grpc::CreateCustomChannel(server_->address(), grpc::InsecureChannelCredentials(), arguments));
  v1::RecognizeRequest request;
  *request.add_objects() = Object(std::string(128u << 20, 'a'), "c1", 0, 0, 0);
  ResetPeakRss(server_->pid());
  const double before = PeakRssMib(server_->pid());
  grpc::ClientContext context;
  SetDeadline(context);
  v1::RecognizeResponse response;
  const grpc::Status status = compressing->Recognize(&context, request, &response);
  EXPECT_TRUE(status.error_code() == grpc::StatusCode::UNIMPLEMENTED ||
              status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED)
      << StatusText(status);
  EXPECT_LT(PeakRssMib(server_->pid()) - before, 64) << "the server inflated the request";
  ExpectServingPromptly("after the compressed request");
}

// Item 2: a chunked body of unbounded length is cut off at the limit with
// the documented 413, not buffered whole.
TEST_F(HostileClient, AChunkedBodyIsCutOffAtTheLimit) {
  Start({"--max-message-mb", "1"});
  ResetPeakRss(server_->pid());
  const double before = PeakRssMib(server_->pid());
  RawConnection connection(http_port());
  ASSERT_TRUE(connection.connected());
  ASSERT_TRUE(connection.Send(PostHead(http_port(), "/v1/RecognitionService/Recognize",
                                       "Content-Type: application/json\r\n"
                                       "Transfer-Encoding: chunked\r\n")));
  const std::string chunk = "100000\r\n" + std::string(1 << 20, 'a') + "\r\n";
  int sent = 0;
  while (sent < 300 && connection.Send(chunk, Seconds(2))) ++sent;
  EXPECT_LT(sent, 300) << "the server read 300 MB of a body over a 1 MB limit";
  const std::string answer = connection.Receive(Seconds(10));
  EXPECT_NE(answer.find(" 413 "), std::string::npos) << answer.substr(0, 400);
  EXPECT_NE(answer.find("--max-message-mb"), std::string::npos) << answer.substr(0, 400);
  EXPECT_LT(PeakRssMib(server_->pid()) - before, 64) << "the server buffered the body";
}

// Item 3: clients that trickle their request head one byte at a time hold
// only their own connections, and are cut off with 408.
TEST_F(HostileClient, ClientsTricklingTheirHeadersStarveNobodyAndAreCutOff) {
  Start();
  const std::string head = PostHead(http_port(), "/v1/ModelService/ListModels",
                                    "Content-Type: application/json\r\nContent-Length: 2\r\n");
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int i = 0; i < 4; ++i) {
    slow.push_back(std::make_unique<RawConnection>(http_port()));
    ASSERT_TRUE(slow.back()->connected());
  }
  const auto start = Clock::now();
  size_t position = 0;
  bool cut_off = false;
  std::string answer;
  // One byte per connection every 200 ms: forever, were it not cut off.
  while (!cut_off && Clock::now() - start < Seconds(40)) {
    for (auto& connection : slow) connection->Send(head.substr(position % head.size(), 1));
    ++position;
    if (position == 10) ExpectServingPromptly("while 4 clients trickle their headers");
    bool closed = false;
    answer = slow.front()->Receive(Seconds(0.2), &closed);
    cut_off = closed || !answer.empty();
  }
  const Seconds took = Clock::now() - start;
  EXPECT_TRUE(cut_off) << "a trickling client was served for 40 s";
  EXPECT_NE(answer.find(" 408 "), std::string::npos) << answer;
  EXPECT_LT(took.count(), 30);
  ExpectServingPromptly("after the tricklers");
}

// Item 3: idle connections, and more of them than the per-client cap.
TEST_F(HostileClient, IdleConnectionsAreCappedPerClientAndTheCapIsNamed) {
  Start({"--http-max-connections-per-client", "6"});
  std::vector<std::unique_ptr<RawConnection>> idle;
  for (int i = 0; i < 5; ++i) idle.push_back(std::make_unique<RawConnection>(http_port()));
  ExpectServingPromptly("with 5 idle connections open");
  idle.push_back(std::make_unique<RawConnection>(http_port()));
  // Give the server a moment to count the sixth before the seventh comes.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  RawConnection over(http_port());
  bool closed = false;
  const std::string refused = over.Receive(Seconds(5), &closed);
  EXPECT_TRUE(closed);
  EXPECT_NE(refused.find(" 503 "), std::string::npos) << refused;
  EXPECT_NE(refused.find("--http-max-connections-per-client"), std::string::npos) << refused;
  idle.clear();
  EXPECT_TRUE(PollUntil([&] { return bool(HealthIsPrompt()); }, Seconds(10),
                        std::chrono::milliseconds(50)));
}

// Item 3: HTTP WatchJob streams (a robot token is enough) hold their own
// connections only; the job's time bounds them.
TEST_F(HostileClient, OpenWatchJobStreamsStarveNeitherHealthNorUnaryCalls) {
  Start();
  auto demos = v1::DemonstrationService::NewStub(channel_);
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::Demonstration stored;
    auto writer = demos->UploadDemonstration(&context, &stored);
    for (const auto& message : UploadMessages(SyntheticScene("slow_category", 3000, 15)))
      ASSERT_TRUE(writer->Write(message));
    writer->WritesDone();
    ASSERT_TRUE(writer->Finish().ok());
  }
  auto models = v1::ModelService::NewStub(channel_);
  v1::Job job;
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::LearnRequest learn;
    learn.set_category("slow_category");
    ASSERT_TRUE(models->Learn(&context, learn, &job).ok());
  }
  std::vector<std::future<void>> watchers;
  for (int i = 0; i < 4; ++i) {
    watchers.push_back(std::async(std::launch::async, [&] {
      httplib::Client client("127.0.0.1", http_port());
      client.set_read_timeout(std::chrono::seconds(300));
      client.Post("/v1/ModelService/WatchJob", "{\"id\":\"" + job.id() + "\"}", "application/json");
    }));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ExpectServingPromptly("while 4 HTTP WatchJob streams are open");
  grpc::ClientContext context;
  SetDeadline(context);
  v1::CancelJobRequest cancel;
  cancel.set_id(job.id());
  v1::Job cancelled;
  ASSERT_TRUE(models->CancelJob(&context, cancel, &cancelled).ok());
  for (auto& watcher : watchers) watcher.get();
}

// Item 4: an upload that sends its header and then nothing is ended after
// --stream-idle-seconds, and a slow one after --max-call-seconds.
TEST_F(HostileClient, StalledAndEndlessUploadStreamsAreEnded) {
  Start({"--stream-idle-seconds", "2", "--max-call-seconds", "4"});
  auto demos = v1::DemonstrationService::NewStub(channel_);
  const auto messages = UploadMessages(SyntheticScene("stalled", 200, 3), 1);
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::Demonstration stored;
    auto writer = demos->UploadDemonstration(&context, &stored);
    ASSERT_TRUE(writer->Write(messages[0]));
    const auto start = Clock::now();
    const grpc::Status status = writer->Finish();
    EXPECT_FALSE(status.ok());
    EXPECT_LT(Seconds(Clock::now() - start).count(), 15) << "the stalled stream lived on";
  }
  EXPECT_TRUE(server_->WaitForLog({"--stream-idle-seconds"}, Seconds(5))) << server_->LogText();
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::Demonstration stored;
    auto writer = demos->UploadDemonstration(&context, &stored);
    const auto start = Clock::now();
    // One snapshot a second: never idle, but never done either.
    for (size_t i = 0; i < messages.size() && writer->Write(messages[i]); ++i)
      std::this_thread::sleep_for(std::chrono::seconds(1));
    EXPECT_FALSE(writer->Finish().ok());
    EXPECT_LT(Seconds(Clock::now() - start).count(), 15) << "the endless stream lived on";
  }
  EXPECT_TRUE(server_->WaitForLog({"--max-call-seconds"}, Seconds(5))) << server_->LogText();
}

// Item 4: streams beyond --max-streams are refused, naming it, and the
// ones open starve nobody.
TEST_F(HostileClient, StreamsBeyondTheLimitAreRefusedNamingIt) {
  Start({"--max-streams", "3", "--stream-idle-seconds", "30"});
  auto demos = v1::DemonstrationService::NewStub(channel_);
  const auto header = UploadMessages(SyntheticScene("stalled", 2, 3))[0];
  struct Open {
    grpc::ClientContext context;
    v1::Demonstration stored;
    std::unique_ptr<grpc::ClientWriter<v1::UploadDemonstrationRequest>> writer;
  };
  std::vector<std::unique_ptr<Open>> open;
  for (int i = 0; i < 3; ++i) {
    open.push_back(std::make_unique<Open>());
    SetDeadline(open.back()->context);
    open.back()->writer = demos->UploadDemonstration(&open.back()->context, &open.back()->stored);
    ASSERT_TRUE(open.back()->writer->Write(header));
  }
  // The server has taken all three once a fourth is refused. A fourth let
  // in while one of the three is still on its way is a header alone, which
  // the server refuses at once (had it waited for more, it would hold the
  // poll for the stream idle time).
  grpc::Status refused;
  ASSERT_TRUE(PollUntil(
      [&] {
        grpc::ClientContext context;
        SetDeadline(context);
        v1::Demonstration stored;
        auto writer = demos->UploadDemonstration(&context, &stored);
        writer->Write(header);
        writer->WritesDone();
        refused = writer->Finish();
        return refused.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
      },
      Seconds(10), std::chrono::milliseconds(100)))
      << StatusText(refused);
  EXPECT_NE(refused.error_message().find("--max-streams"), std::string::npos)
      << refused.error_message();
  ExpectServingPromptly("while --max-streams uploads stall");
  for (auto& stream : open) stream->context.TryCancel();
}

// Items 5 and 8: what a web page in the user's browser can send on the
// quick start's set-up (loopback, auth off), and curl's default form type.
TEST_F(HostileClient, CrossSitePostsAndForeignHostsAreRefusedAndChangeNothing) {
  Start({"--http-allowed-hosts", "sightline.lab"});
  auto demos = v1::DemonstrationService::NewStub(channel_);
  v1::Demonstration stored;
  {
    grpc::ClientContext context;
    SetDeadline(context);
    auto writer = demos->UploadDemonstration(&context, &stored);
    for (const auto& message : UploadMessages(SyntheticScene("kept", 5, 3)))
      ASSERT_TRUE(writer->Write(message));
    writer->WritesDone();
    ASSERT_TRUE(writer->Finish().ok());
  }
  const std::string path = "/v1/DemonstrationService/DeleteDemonstration";
  const std::string body = "{\"id\":\"" + stored.id() + "\"}";
  httplib::Client web("127.0.0.1", http_port());
  const auto expect_refused = [&](const httplib::Result& answer, int status,
                                  const std::string& names) {
    ASSERT_TRUE(answer);
    EXPECT_EQ(answer->status, status) << answer->body;
    EXPECT_NE(answer->body.find(names), std::string::npos) << answer->body;
  };
  // A form or text/plain needs no CORS preflight, so a page may send it.
  expect_refused(web.Post(path, body, "text/plain"), 415, "Content-Type");
  expect_refused(web.Post(path, body, "application/x-www-form-urlencoded"), 415,
                 "application/json");
  // DNS rebinding: the page's own name, resolved to 127.0.0.1.
  expect_refused(web.Post(path, {{"Host", "evil.example:" + std::to_string(http_port())}}, body,
                          "application/json"),
                 403, "Host");
  expect_refused(web.Post(path, {{"Origin", "http://evil.example"}}, body, "application/json"), 403,
                 "Origin");
  expect_refused(web.Get("/metrics", {{"Host", "evil.example"}}), 403, "Host");
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetDemonstrationRequest get;
    get.set_id(stored.id());
    v1::Demonstration still;
    EXPECT_TRUE(demos->GetDemonstration(&context, get, &still).ok()) << "a refusal deleted it";
  }
  // The server's own names and pages are served.
  const auto listed = web.Post("/v1/DemonstrationService/ListDemonstrations",
                               {{"Host", "sightline.lab:" + std::to_string(http_port())},
                                {"Origin", "http://sightline.lab:" + std::to_string(http_port())}},
                               "{}", "application/json");
  ASSERT_TRUE(listed);
  EXPECT_EQ(listed->status, 200) << listed->body;
  const auto local = web.Post("/v1/DemonstrationService/ListDemonstrations",
                              {{"Host", "localhost:" + std::to_string(http_port())}}, "{}",
                              "application/json; charset=utf-8");
  ASSERT_TRUE(local);
  EXPECT_EQ(local->status, 200) << local->body;
}

// Item 11 (in part): a head over the server's size and a URI over
// httplib's say what they are, not "a POST needs a body".
TEST_F(HostileClient, OversizedHeadsAndUrisAreNamedForWhatTheyAre) {
  Start();
  {
    RawConnection connection(http_port());
    connection.Send(PostHead(http_port(), "/v1/ModelService/ListModels",
                             "X-Filler: " + std::string(100'000, 'x') + "\r\n"),
                    Seconds(5));
    const std::string answer = connection.Receive(Seconds(10));
    EXPECT_NE(answer.find(" 431 "), std::string::npos) << answer.substr(0, 300);
    EXPECT_EQ(answer.find("needs a body"), std::string::npos) << answer.substr(0, 300);
  }
  {
    RawConnection connection(http_port());
    connection.Send("GET /" + std::string(20'000, 'a') + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    const std::string answer = connection.Receive(Seconds(10));
    EXPECT_NE(answer.find(" 414 "), std::string::npos) << answer.substr(0, 300);
    EXPECT_NE(answer.find("request line"), std::string::npos) << answer.substr(0, 300);
  }
  ExpectServingPromptly("after oversized heads");
}

// Request smuggling. Each head or chunked body below is one a lenient
// parser frames differently from a strict proxy in front of it: a space
// before the colon of Transfer-Encoding (TE.CL: by Content-Length the body
// ends after the chunk size, and the chunk's data is a second request), a
// folded line, a bare CR or bare LF in the head, a NUL in a value, two
// Hosts or none, a chunked HTTP/1.0 body, field names and request lines
// that are not the RFC's, and chunk lines ending in a bare LF. Behind each
// the client pipelines a GET /healthz. Each must get one 400, naming what
// is wrong, and the connection must close without the GET answered.
TEST_F(HostileClient, HeadsAndChunksThatCouldSmuggleARequestAreRefused) {
  Start();
  const std::string host = "Host: 127.0.0.1:" + std::to_string(http_port()) + "\r\n";
  const std::string post =
      "POST /v1/ModelService/ListModels HTTP/1.1\r\n" + host + "Content-Type: application/json\r\n";
  const std::string smuggled = "GET /healthz HTTP/1.1\r\n" + host + "\r\n";
  ASSERT_GE(smuggled.size(), 16u);
  ASSERT_LT(smuggled.size(), 256u);
  char size[2];
  std::to_chars(size, size + 2, smuggled.size(), 16);
  const std::string chunk_size(size, 2);  // so that "xx\r\n" is a Content-Length of 4
  struct Case {
    std::string what;
    std::string bytes;
    std::string named;  // in the refusal
  };
  const std::vector<Case> cases = {
      {"TE.CL: a space before the colon",
       post + "Content-Length: 4\r\nTransfer-Encoding : chunked\r\n\r\n" + chunk_size + "\r\n" +
           smuggled + "\r\n0\r\n\r\n",
       "whitespace between the field name 'Transfer-Encoding' and its colon"},
      {"a folded line",
       post + "Content-Length: 2\r\nX-Note: a\r\n Transfer-Encoding: chunked\r\n\r\n{}" + smuggled,
       "obs-fold"},
      {"a bare CR in a value",
       post + "Content-Length: 2\r\nX-Note: a\rTransfer-Encoding: chunked\r\n\r\n{}" + smuggled,
       "bare CR"},
      {"a bare LF ending a line",
       post + "Content-Length: 2\r\nTransfer-Encoding: chunked\n\r\n{}" + smuggled, "bare LF"},
      {"a NUL in a value",
       post + "Content-Length: 2\r\nX-Note: a" + std::string(1, '\0') + "b\r\n\r\n{}" + smuggled,
       "control character 0x00"},
      {"two Hosts", post + "Host: sightline.lab\r\nContent-Length: 2\r\n\r\n{}" + smuggled,
       "Host: 2 of them"},
      {"no Host", "GET /healthz HTTP/1.1\r\n\r\n" + smuggled, "Host: missing"},
      {"a chunked HTTP/1.0 body",
       "POST /v1/ModelService/ListModels HTTP/1.0\r\n" + host +
           "Content-Type: application/json\r\nConnection: Keep-Alive\r\n"
           "Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n" +
           smuggled,
       "HTTP/1.0"},
      {"a field name that is not a token",
       post + "Content-Length: 2\r\nX(Note): a\r\n\r\n{}" + smuggled, "not a token character"},
      {"two spaces in the request line", "GET  /healthz HTTP/1.1\r\n" + host + "\r\n" + smuggled,
       "request line"},
      {"a request line of two parts", "GET /healthz\r\n" + host + "\r\n" + smuggled,
       "request line"},
      {"HTTP/1.2", "GET /healthz HTTP/1.2\r\n" + host + "\r\n" + smuggled, "'HTTP/1.2'"},
      {"a chunk-size line ending in a bare LF",
       post + "Transfer-Encoding: chunked\r\n\r\n2\n{}\r\n0\r\n\r\n" + smuggled, "chunked framing"},
      {"chunk data followed by a bare LF",
       post + "Transfer-Encoding: chunked\r\n\r\n2\r\n{}\n" + smuggled + "0\r\n\r\n",
       "chunked framing"},
  };
  const std::regex status_line(R"(HTTP/1\.1 \d{3} )");
  for (const Case& attack : cases) {
    RawConnection connection(http_port());
    ASSERT_TRUE(connection.connected());
    ASSERT_TRUE(connection.Send(attack.bytes)) << attack.what;
    connection.FinishSending();
    bool closed = false;
    const std::string answer = connection.Receive(Seconds(15), &closed);
    EXPECT_TRUE(answer.starts_with("HTTP/1.1 400 ")) << attack.what << ":\n" << answer;
    EXPECT_NE(answer.find(attack.named), std::string::npos) << attack.what << ":\n" << answer;
    EXPECT_EQ(std::distance(std::sregex_iterator(answer.begin(), answer.end(), status_line),
                            std::sregex_iterator()),
              1)
        << attack.what << ": more than one response:\n"
        << answer;
    EXPECT_EQ(answer.find("\"status\":\"ok\""), std::string::npos)
        << attack.what << ": the pipelined GET was answered:\n"
        << answer;
    EXPECT_TRUE(closed) << attack.what << ": the connection stayed open";
  }
  ExpectServingPromptly("after the smuggling attempts");
}

}  // namespace
}  // namespace sightline::integration

namespace sightline::integration {
namespace {

// Item 6: one flipped byte in one model's row. Every other model keeps
// answering; the damaged one is named in listings, /readyz, /metrics, the
// log and `sightline admin check`, and refused when asked for by name.
class DamagedModel : public ServerTest {};

TEST_F(DamagedModel, IsReportedAndSkippedWhileEveryOtherModelAnswers) {
  const auto kept = SyntheticScene("kept", 20, 4);
  UploadOrDie(kept);
  UploadOrDie(SyntheticScene("broken", 20, 4));
  ASSERT_EQ(LearnAndWait("kept", v1::TOPOLOGY_STRATEGY_STAR).state(), v1::JOB_STATE_SUCCEEDED);
  ASSERT_EQ(LearnAndWait("broken", v1::TOPOLOGY_STRATEGY_STAR).state(), v1::JOB_STATE_SUCCEEDED);
  Disconnect();
  StopServer();
  // Byte 20 of the record, changed to another value.
  const CliResult flipped = RunProgram(
      {"/usr/bin/env", "sqlite3", db_path().string(),
       "UPDATE models SET bytes = substr(bytes, 1, 19) || CASE WHEN substr(bytes, 20, 1) = X'41' "
       "THEN X'42' ELSE X'41' END || substr(bytes, 21) WHERE name = 'broken'"},
      dir());
  ASSERT_EQ(flipped.code(), 0) << flipped.err;
  StartServer({"--http-listen", "127.0.0.1:0"});

  v1::RecognizeRequest request;
  for (const auto& object : kept.snapshots.front().objects()) *request.add_objects() = object;
  v1::RecognizeResponse recognized;
  ASSERT_TRUE(Recognize(request, &recognized).ok());
  ASSERT_FALSE(recognized.instances().empty());
  EXPECT_EQ(recognized.instances(0).category(), "kept");
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::PredictPosesRequest predict;
    *predict.mutable_objects() = request.objects();
    v1::PredictPosesResponse predicted;
    EXPECT_TRUE(recognition().PredictPoses(&context, predict, &predicted).ok());
  }
  request.add_categories("broken");
  EXPECT_RPC_ERROR(Recognize(request, &recognized), grpc::StatusCode::DATA_LOSS, "model 'broken'");

  grpc::ClientContext context;
  SetDeadline(context);
  v1::ListModelsResponse listed;
  ASSERT_TRUE(models().ListModels(&context, v1::ListModelsRequest(), &listed).ok());
  ASSERT_EQ(listed.models_size(), 2);
  EXPECT_EQ(listed.models(0).name(), "broken");
  EXPECT_NE(listed.models(0).damage().find("checksum"), std::string::npos)
      << listed.models(0).damage();
  EXPECT_TRUE(listed.models(1).damage().empty());

  const CliResult cli = Cli({"models"});
  EXPECT_EQ(cli.code(), 0) << cli.err;
  EXPECT_NE(cli.out.find("DAMAGED"), std::string::npos) << cli.out;
  EXPECT_NE(cli.out.find("kept"), std::string::npos) << cli.out;

  httplib::Client web("127.0.0.1", server().http_port());
  const auto ready = web.Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 200);
  EXPECT_NE(ready->body.find("broken version 1"), std::string::npos) << ready->body;
  const auto metrics = web.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->body.find("sightline_models_damaged 1"), std::string::npos);
  EXPECT_TRUE(server().WaitForLog({"\"model.damaged\"", "broken"}, Seconds(5)));

  const CliResult check = RawCli({"admin", "check", "--store", "sqlite://" + db_path().string()});
  EXPECT_NE(check.code(), 0) << check.out;
  EXPECT_NE((check.out + check.err).find("broken"), std::string::npos) << check.out << check.err;
}

// Item 11: `admin check` called an empty database file consistent (and the
// server started on it as a new store; tests/server/sightlined_test.cc).
TEST_F(DamagedModel, AnEmptyDatabaseFileFailsAdminCheck) {
  const std::filesystem::path empty = dir() / "empty.db";
  std::ofstream(empty).flush();
  const CliResult check = RawCli({"admin", "check", "--store", "sqlite://" + empty.string()});
  EXPECT_NE(check.code(), 0) << check.out;
  EXPECT_NE(check.err.find("is an empty file (0 bytes)"), std::string::npos) << check.err;
  EXPECT_EQ(std::filesystem::file_size(empty), 0u);
}

}  // namespace
}  // namespace sightline::integration
