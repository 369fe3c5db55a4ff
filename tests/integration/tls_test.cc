// TLS on the gRPC port: server certificates, mTLS, reload on SIGHUP, the
// startup checks of --tls-cert/--tls-key and the plaintext rule, and the
// `sightline` CLI's --ca-file/--cert/--key, and the same on the HTTPS port
// of --http-listen. Certificates are made for each test with the openssl
// command.

#include <arpa/inet.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "grpc/health/v1/health.grpc.pb.h"
#include "tests/integration/server_process.h"
#include "tests/support/build_paths.h"

// Last: its <resolv.h> defines _res, which breaks headers included after it.
#include <httplib.h>

namespace sightline::integration {
namespace {

using testing::CliProgram;
using testing::SightlinedProgram;

namespace fs = std::filesystem;

// A CA, or a certificate and its key.
struct Pem {
  fs::path cert;
  fs::path key;
};

class Tls : public ::testing::Test {
 protected:
  void SetUp() override {
    // httplib's HTTPS client writes through OpenSSL, whose write() to a
    // connection the server closed (a refused handshake) raises SIGPIPE.
    std::signal(SIGPIPE, SIG_IGN);
    ca1_ = MakeCa("ca1");
    ca2_ = MakeCa("ca2");
    server1_ = MakeLeaf("server1", ca1_, "localhost", "serverAuth",
                        "subjectAltName=IP:127.0.0.1,DNS:localhost");
    server2_ = MakeLeaf("server2", ca2_, "localhost", "serverAuth",
                        "subjectAltName=IP:127.0.0.1,DNS:localhost");
    client1_ = MakeLeaf("client1", ca1_, "robot-1", "clientAuth", "");
    client2_ = MakeLeaf("client2", ca2_, "robot-2", "clientAuth", "");
    // The files the server is pointed at; the tests replace their contents.
    served_ = {dir() / "served.pem", dir() / "served.key"};
    fs::copy_file(server1_.cert, served_.cert);
    fs::copy_file(server1_.key, served_.key);
  }

  const fs::path& dir() const { return dir_.path(); }

  void Openssl(std::vector<std::string> args) {
    args.insert(args.begin(), {"/usr/bin/env", "openssl"});
    const CliResult result = RunProgram(args, dir(), Seconds(60));
    ASSERT_EQ(result.code(), 0) << "openssl failed: " << result.err;
  }

  Pem MakeCa(const std::string& name) {
    Pem ca{dir() / (name + ".pem"), dir() / (name + ".key")};
    Openssl({"req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes",
             "-keyout", ca.key.string(), "-out", ca.cert.string(), "-days", "2", "-subj",
             "/CN=Sightline test " + name, "-addext", "basicConstraints=critical,CA:TRUE",
             "-addext", "keyUsage=critical,keyCertSign,cRLSign"});
    return ca;
  }

  Pem MakeLeaf(const std::string& name, const Pem& ca, const std::string& common_name,
               const std::string& usage, const std::string& san) {
    Pem leaf{dir() / (name + ".pem"), dir() / (name + ".key")};
    const fs::path csr = dir() / (name + ".csr");
    const fs::path extensions = dir() / (name + ".ext");
    std::ofstream(extensions) << "extendedKeyUsage=" << usage << "\n" << san << "\n";
    Openssl({"req", "-new", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes",
             "-keyout", leaf.key.string(), "-out", csr.string(), "-subj", "/CN=" + common_name});
    Openssl({"x509", "-req", "-in", csr.string(), "-CA", ca.cert.string(), "-CAkey",
             ca.key.string(), "-CAcreateserial", "-days", "2", "-out", leaf.cert.string(),
             "-extfile", extensions.string()});
    return leaf;
  }

  std::unique_ptr<ServerProcess> StartServer(std::vector<std::string> extra_args) {
    return std::make_unique<ServerProcess>(
        ServerProcess::Options{dir(), dir() / "sightline.db", std::move(extra_args)});
  }
  std::vector<std::string> TlsArgs() const {
    return {"--tls-cert", served_.cert.string(), "--tls-key", served_.key.string()};
  }

  // sightlined run to its end with these flags (expected to refuse to start).
  CliResult RunServer(std::vector<std::string> args) {
    args.insert(args.begin(),
                {SightlinedProgram(), "--store", "sqlite://" + (dir() / "refused.db").string()});
    return RunProgram(args, dir(), Seconds(60));
  }

  static std::string ReadText(const fs::path& path) { return ReadFileText(path); }
  // Replaces `to` in one rename, as a deployment tool would.
  void Replace(const fs::path& to, const std::string& text) {
    const fs::path next = to.string() + ".next";
    std::ofstream(next, std::ios::binary) << text;
    fs::rename(next, to);
  }

  TempDir dir_;
  Pem ca1_, ca2_, server1_, server2_, client1_, client2_, served_;
};

std::shared_ptr<grpc::ChannelCredentials> Trusting(const Pem& ca, const Pem* client = nullptr) {
  grpc::SslCredentialsOptions options;
  options.pem_root_certs = ReadFileText(ca.cert);
  if (client != nullptr) {
    options.pem_cert_chain = ReadFileText(client->cert);
    options.pem_private_key = ReadFileText(client->key);
  }
  return grpc::SslCredentials(options);
}

// A new channel with its own connection (no subchannel shared with earlier
// channels), so each call makes a fresh handshake.
std::shared_ptr<grpc::Channel> NewChannel(const std::string& address,
                                          const std::shared_ptr<grpc::ChannelCredentials>& creds) {
  grpc::ChannelArguments arguments;
  arguments.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel(address, creds, arguments);
}

grpc::Status Check(const std::shared_ptr<grpc::Channel>& channel) {
  auto health = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  return health->Check(&context, request, &response);
}

grpc::Status Check(const std::string& address,
                   const std::shared_ptr<grpc::ChannelCredentials>& creds) {
  return Check(NewChannel(address, creds));
}

// A TCP connection to 127.0.0.1:port; -1 if it cannot be made.
int ConnectLoopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string Text(const grpc::Status& status) {
  return std::to_string(status.error_code()) + " " + status.error_message();
}

TEST_F(Tls, ClientTrustingTheServersCaConnectsAndOtherClientsFail) {
  auto server = StartServer(TlsArgs());
  ASSERT_EQ(server->LogLines("startup.serving").size(), 1u);
  EXPECT_NE(server->LogLines("startup.serving")[0].find("\"tls\":\"tls\""), std::string::npos)
      << server->LogText();

  const grpc::Status trusted = Check(server->address(), Trusting(ca1_));
  EXPECT_TRUE(trusted.ok()) << Text(trusted);
  const grpc::Status wrong_ca = Check(server->address(), Trusting(ca2_));
  EXPECT_EQ(wrong_ca.error_code(), grpc::StatusCode::UNAVAILABLE) << Text(wrong_ca);
  const grpc::Status plaintext = Check(server->address(), grpc::InsecureChannelCredentials());
  EXPECT_FALSE(plaintext.ok());
  // Without --tls-client-ca a client certificate is neither asked for nor in the way.
  const grpc::Status with_cert = Check(server->address(), Trusting(ca1_, &client1_));
  EXPECT_TRUE(with_cert.ok()) << Text(with_cert);
}

TEST_F(Tls, MutualTlsRequiresAClientCertificateSignedByTheClientCa) {
  std::vector<std::string> args = TlsArgs();
  args.insert(args.end(), {"--tls-client-ca", ca1_.cert.string()});
  auto server = StartServer(args);
  EXPECT_NE(server->LogLines("startup.serving")[0].find("\"tls\":\"mtls\""), std::string::npos)
      << server->LogText();

  const grpc::Status no_cert = Check(server->address(), Trusting(ca1_));
  EXPECT_FALSE(no_cert.ok());
  const grpc::Status other_ca = Check(server->address(), Trusting(ca1_, &client2_));
  EXPECT_FALSE(other_ca.ok());
  const grpc::Status signed_cert = Check(server->address(), Trusting(ca1_, &client1_));
  EXPECT_TRUE(signed_cert.ok()) << Text(signed_cert);
}

TEST_F(Tls, SighupServesTheReplacedCertificateToNewConnections) {
  auto server = StartServer(TlsArgs());
  auto open_before = NewChannel(server->address(), Trusting(ca1_));
  ASSERT_TRUE(Check(open_before).ok());

  Replace(served_.key, ReadText(server2_.key));
  Replace(served_.cert, ReadText(server2_.cert));
  kill(server->pid(), SIGHUP);
  EXPECT_TRUE(server->WaitForLog({"\"tls.reloaded\""}, Seconds(10))) << server->LogText();
  // The reload is done when it is logged; the poll bounds it anyway.
  EXPECT_TRUE(PollUntil([&] { return Check(server->address(), Trusting(ca2_)).ok(); }, Seconds(10),
                        std::chrono::milliseconds(100)))
      << server->LogText();
  const grpc::Status old_ca = Check(server->address(), Trusting(ca1_));
  EXPECT_EQ(old_ca.error_code(), grpc::StatusCode::UNAVAILABLE) << Text(old_ca);
  // The connection opened before the reload carries on with the old certificate.
  const grpc::Status still_open = Check(open_before);
  EXPECT_TRUE(still_open.ok()) << Text(still_open);
}

// GET /healthz over HTTPS on `port`, trusting `ca`, presenting `client` if
// given; the HTTP status, or 0 when the handshake failed.
int HttpsHealth(int port, const Pem& ca, const Pem* client) {
  auto https = client == nullptr
                   ? std::make_unique<httplib::SSLClient>("127.0.0.1", port)
                   : std::make_unique<httplib::SSLClient>("127.0.0.1", port, client->cert.string(),
                                                          client->key.string());
  https->set_ca_cert_path(ca.cert.string().c_str());
  https->enable_server_certificate_verification(true);
  https->set_connection_timeout(std::chrono::seconds(10));
  https->set_read_timeout(std::chrono::seconds(20));
  auto answer = https->Get("/healthz");
  return answer ? answer->status : 0;
}

TEST_F(Tls, HttpsPortHasTheSameCertificateClientCheckAndReload) {
  std::vector<std::string> args = TlsArgs();
  args.insert(args.end(), {"--tls-client-ca", ca1_.cert.string(), "--http-listen", "127.0.0.1:0"});
  auto server = StartServer(args);
  const int port = server->http_port();
  ASSERT_GT(port, 0) << server->LogText();

  EXPECT_EQ(HttpsHealth(port, ca1_, &client1_), 200);
  EXPECT_EQ(HttpsHealth(port, ca2_, &client1_), 0) << "a server certificate of the wrong CA";
  EXPECT_EQ(HttpsHealth(port, ca1_, nullptr), 0) << "no client certificate";
  EXPECT_EQ(HttpsHealth(port, ca1_, &client2_), 0) << "a client certificate of another CA";
  httplib::Client plain("127.0.0.1", port);
  plain.set_read_timeout(std::chrono::seconds(10));
  auto plain_answer = plain.Get("/healthz");
  EXPECT_TRUE(!plain_answer || plain_answer->status != 200) << "plaintext on the HTTPS port";
  // An RPC over HTTPS reaches the API.
  httplib::SSLClient https("127.0.0.1", port, client1_.cert.string(), client1_.key.string());
  https.set_ca_cert_path(ca1_.cert.string().c_str());
  https.enable_server_certificate_verification(true);
  auto listed = https.Post("/v1/ModelService/ListModels", "{}", "application/json");
  ASSERT_TRUE(listed);
  EXPECT_EQ(listed->status, 200) << listed->body;

  // SIGHUP: new HTTPS connections get the CA2 certificate, as gRPC ones do.
  Replace(served_.key, ReadText(server2_.key));
  Replace(served_.cert, ReadText(server2_.cert));
  kill(server->pid(), SIGHUP);
  ASSERT_TRUE(server->WaitForLog({"\"tls.reloaded\""}, Seconds(10))) << server->LogText();
  EXPECT_TRUE(PollUntil([&] { return HttpsHealth(port, ca2_, &client1_) == 200; }, Seconds(10),
                        std::chrono::milliseconds(100)));
  EXPECT_EQ(HttpsHealth(port, ca1_, &client1_), 0);
  EXPECT_TRUE(Check(server->address(), Trusting(ca2_, &client1_)).ok());
}

// TLS 1.2 without forward secrecy or with CBC and SHA-1 is refused on both
// ports; the AEAD suites with ECDHE are what either negotiates.
TEST_F(Tls, BothPortsRefuseTls12SuitesWithoutForwardSecrecyOrAead) {
  std::vector<std::string> args = TlsArgs();
  args.insert(args.end(), {"--http-listen", "127.0.0.1:0"});
  auto server = StartServer(args);
  ASSERT_GT(server->http_port(), 0) << server->LogText();
  auto handshake = [&](int port, const std::string& cipher) {
    return RunProgram({"/usr/bin/env", "openssl", "s_client", "-connect",
                       "127.0.0.1:" + std::to_string(port), "-tls1_2", "-cipher", cipher, "-alpn",
                       "h2,http/1.1", "-CAfile", ca1_.cert.string()},
                      dir(), Seconds(30))
        .code();
  };
  for (const int port : {server->port(), server->http_port()}) {
    for (const char* weak : {"AES128-SHA", "AES256-GCM-SHA384", "ECDHE-ECDSA-AES128-SHA"})
      EXPECT_NE(handshake(port, weak), 0) << weak << " negotiated on port " << port;
    EXPECT_EQ(handshake(port, "ECDHE-ECDSA-AES128-GCM-SHA256"), 0) << "port " << port;
  }
}

// Connections that stall before their first call are closed on the gRPC
// port, as on the HTTPS one: an idle TCP connection, half a TLS
// ClientHello, an HTTP/2 preface without SETTINGS.
TEST_F(Tls, TheGrpcPortClosesConnectionsStalledInTheirHandshake) {
  auto tls = StartServer(TlsArgs());
  fs::create_directories(dir() / "plain");
  ServerProcess plain(
      ServerProcess::Options{dir() / "plain", dir() / "plain" / "sightline.db", {}});
  auto open = [](int port, const std::string& first_bytes) {
    const int fd = ConnectLoopback(port);
    EXPECT_GE(fd, 0);
    if (!first_bytes.empty()) {
      EXPECT_EQ(::send(fd, first_bytes.data(), first_bytes.size(), MSG_NOSIGNAL),
                static_cast<ssize_t>(first_bytes.size()));
    }
    timeval wait{30, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
    return fd;
  };
  // A TLS record header and the start of a ClientHello, then nothing.
  const std::string half_hello("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11);
  const std::vector<std::pair<std::string, int>> stalled = {
      {"idle TCP, TLS port", open(tls->port(), "")},
      {"half a ClientHello", open(tls->port(), half_hello)},
      {"idle TCP, plaintext port", open(plain.port(), "")},
      {"HTTP/2 preface without SETTINGS", open(plain.port(), "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n")}};
  for (const auto& [what, fd] : stalled) {
    // Whatever the server sends first, then the end of the connection.
    char buffer[512];
    ssize_t got = 0;
    while ((got = ::recv(fd, buffer, sizeof buffer, 0)) > 0) {
    }
    EXPECT_TRUE(got == 0 || errno == ECONNRESET) << what << ": still open after 30 s";
    ::close(fd);
  }
  EXPECT_TRUE(Check(tls->address(), Trusting(ca1_, nullptr)).ok()) << "a good client afterwards";
}

// Idle TCP connections that never start their TLS handshake hold only
// themselves: HTTPS health checks answer within a second meanwhile
// (hostile clients, item 3).
TEST_F(Tls, IdleSocketsOnTheHttpsPortStallNobody) {
  std::vector<std::string> args = TlsArgs();
  args.insert(args.end(), {"--http-listen", "127.0.0.1:0", "--threads", "2"});
  auto server = StartServer(args);
  const int port = server->http_port();
  ASSERT_GT(port, 0) << server->LogText();
  std::vector<int> idle;
  for (int i = 0; i < 4; ++i) {
    const int fd = ConnectLoopback(port);
    ASSERT_GE(fd, 0);
    idle.push_back(fd);
  }
  for (int i = 0; i < 5; ++i) {
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(HttpsHealth(port, ca1_, nullptr), 200);
    EXPECT_LT(Seconds(std::chrono::steady_clock::now() - start).count(), 1.0)
        << "an HTTPS health check waited behind idle sockets";
  }
  for (const int fd : idle) ::close(fd);
}

TEST_F(Tls, SighupWithABrokenKeyKeepsTheOldCertificate) {
  auto server = StartServer(TlsArgs());
  Replace(served_.key, "-----BEGIN PRIVATE KEY-----\nnot a key\n-----END PRIVATE KEY-----\n");
  kill(server->pid(), SIGHUP);
  ASSERT_TRUE(server->WaitForLog({"\"tls.reload_failed\"", "--tls-key"}, Seconds(10)))
      << server->LogText();
  EXPECT_TRUE(server->LogLines("tls.reloaded").empty());

  // A key of another certificate is refused as well.
  Replace(served_.key, ReadText(server2_.key));
  kill(server->pid(), SIGHUP);
  ASSERT_TRUE(server->WaitForLog({"\"tls.reload_failed\"", "does not belong"}, Seconds(10)))
      << server->LogText();
  EXPECT_TRUE(server->running());
  const grpc::Status old_cert = Check(server->address(), Trusting(ca1_));
  EXPECT_TRUE(old_cert.ok()) << Text(old_cert);
  EXPECT_FALSE(Check(server->address(), Trusting(ca2_)).ok());
}

TEST_F(Tls, SighupWithoutTlsIsLoggedAndIgnored) {
  auto server = StartServer({});
  EXPECT_NE(server->LogLines("startup.serving")[0].find("\"tls\":\"off\""), std::string::npos);
  kill(server->pid(), SIGHUP);
  EXPECT_TRUE(server->WaitForLog({"\"tls.reload_skipped\""}, Seconds(10))) << server->LogText();
  EXPECT_TRUE(server->running());
  EXPECT_TRUE(Check(server->address(), grpc::InsecureChannelCredentials()).ok());
}

TEST_F(Tls, StartupRefusesIncompleteOrMismatchedFiles) {
  const CliResult no_key =
      RunServer({"--listen", "127.0.0.1:0", "--tls-cert", served_.cert.string()});
  EXPECT_EQ(no_key.code(), 2) << no_key.err;
  EXPECT_NE(no_key.err.find("--tls-key"), std::string::npos) << no_key.err;

  const CliResult no_cert =
      RunServer({"--listen", "127.0.0.1:0", "--tls-key", served_.key.string()});
  EXPECT_EQ(no_cert.code(), 2) << no_cert.err;
  EXPECT_NE(no_cert.err.find("--tls-cert"), std::string::npos) << no_cert.err;

  const CliResult mismatched =
      RunServer({"--listen", "127.0.0.1:0", "--tls-cert", server1_.cert.string(), "--tls-key",
                 server2_.key.string()});
  EXPECT_EQ(mismatched.code(), 2) << mismatched.err;
  EXPECT_NE(mismatched.err.find("does not belong"), std::string::npos) << mismatched.err;
  EXPECT_NE(mismatched.err.find(server2_.key.string()), std::string::npos) << mismatched.err;

  const CliResult missing =
      RunServer({"--listen", "127.0.0.1:0", "--tls-cert", (dir() / "absent.pem").string(),
                 "--tls-key", served_.key.string()});
  EXPECT_EQ(missing.code(), 2) << missing.err;
  EXPECT_NE(missing.err.find("--tls-cert " + (dir() / "absent.pem").string()), std::string::npos)
      << missing.err;

  const CliResult bad_ca =
      RunServer({"--listen", "127.0.0.1:0", "--tls-cert", served_.cert.string(), "--tls-key",
                 served_.key.string(), "--tls-client-ca", served_.key.string()});
  EXPECT_EQ(bad_ca.code(), 2) << bad_ca.err;
  EXPECT_NE(bad_ca.err.find("--tls-client-ca"), std::string::npos) << bad_ca.err;
}

TEST_F(Tls, PlaintextOnAllInterfacesOnlyWhenAskedFor) {
  const CliResult refused = RunServer({"--listen", "0.0.0.0:0"});
  EXPECT_EQ(refused.code(), 2) << refused.err;
  EXPECT_NE(refused.err.find("\"startup.plaintext_refused\""), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--plaintext"), std::string::npos) << refused.err;

  ChildProcess asked(
      {SightlinedProgram(), "--store", "sqlite://" + (dir() / "plaintext.db").string(), "--listen",
       "0.0.0.0:0", "--plaintext", "--log-format", "json"},
      dir() / "plaintext.out", dir() / "plaintext.log");
  EXPECT_TRUE(PollUntil(
      [&] {
        return ReadFileText(dir() / "plaintext.log").find("\"startup.serving\"") !=
                   std::string::npos ||
               !asked.running();
      },
      Seconds(60)));
  const std::string log = ReadFileText(dir() / "plaintext.log");
  EXPECT_NE(log.find("\"startup.serving\""), std::string::npos) << log;
  EXPECT_NE(log.find("\"tls\":\"off\""), std::string::npos) << log;
  asked.Signal(SIGTERM);
  const auto status = asked.Wait(Seconds(60));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, ExitStatus::Code(0));

  // With TLS all interfaces are fine.
  std::vector<std::string> argv = {SightlinedProgram(),
                                   "--store",
                                   "sqlite://" + (dir() / "tls.db").string(),
                                   "--listen",
                                   "0.0.0.0:0",
                                   "--log-format",
                                   "json"};
  for (const std::string& arg : TlsArgs()) argv.push_back(arg);
  ChildProcess tls(argv, dir() / "tls.out", dir() / "tls.log");
  EXPECT_TRUE(PollUntil(
      [&] {
        return ReadFileText(dir() / "tls.log").find("\"startup.serving\"") != std::string::npos ||
               !tls.running();
      },
      Seconds(60)));
  EXPECT_NE(ReadFileText(dir() / "tls.log").find("\"tls\":\"tls\""), std::string::npos)
      << ReadFileText(dir() / "tls.log");
}

TEST_F(Tls, CliConnectsWithCaFileAndClientCertificate) {
  std::vector<std::string> args = TlsArgs();
  args.insert(args.end(), {"--tls-client-ca", ca1_.cert.string()});
  auto server = StartServer(args);
  auto cli = [&](std::vector<std::string> flags) {
    flags.insert(flags.begin(), {CliProgram(), "--server", server->address(), "--timeout", "20"});
    return RunProgram(flags, dir());
  };

  const CliResult ok = cli({"--ca-file", ca1_.cert.string(), "--cert", client1_.cert.string(),
                            "--key", client1_.key.string(), "models"});
  EXPECT_EQ(ok.code(), 0) << ok.err;

  const CliResult no_cert = cli({"--ca-file", ca1_.cert.string(), "models"});
  EXPECT_EQ(no_cert.code(), 5) << no_cert.err;  // UNAVAILABLE

  const CliResult plaintext = cli({"models"});
  EXPECT_EQ(plaintext.code(), 5) << plaintext.err;

  const std::string absent = (dir() / "absent-ca.pem").string();
  const CliResult missing = cli({"--ca-file", absent, "models"});
  EXPECT_EQ(missing.code(), 2) << missing.err;
  EXPECT_NE(missing.err.find("--ca-file " + absent), std::string::npos) << missing.err;

  const CliResult key_alone =
      cli({"--ca-file", ca1_.cert.string(), "--key", client1_.key.string(), "models"});
  EXPECT_EQ(key_alone.code(), 2) << key_alone.err;
  EXPECT_NE(key_alone.err.find("--cert"), std::string::npos) << key_alone.err;
}

}  // namespace
}  // namespace sightline::integration
