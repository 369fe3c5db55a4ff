#include "server/tls_credentials.h"

#include <arpa/inet.h>
#include <grpc/grpc.h>
#include <grpc/grpc_security.h>
#include <openssl/err.h>
#include <openssl/x509.h>
#include <strings.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "server/pem.h"

namespace sightline::server {
namespace {

std::string ReadFile(const std::string& flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TlsFileError(flag + " " + path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw TlsFileError(flag + " " + path + ": cannot read");
  return text.str();
}

// The newest OpenSSL error, for messages.
std::string OpenSslError() {
  const unsigned long code = ERR_peek_last_error();
  ERR_clear_error();
  if (code == 0) return "no PEM data";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

// Every certificate in `pem`, in order; throws unless there is at least one.
std::vector<Cert> ParseCertificates(const std::string& flag, const std::string& path,
                                    const std::string& pem) {
  bool complete = false;
  std::vector<Cert> certs = ReadPemCertificates(pem, complete);
  if (certs.empty() || !complete)
    throw TlsFileError(flag + " " + path + ": not a PEM certificate file (" + OpenSslError() + ")");
  return certs;
}

Key ParseKey(const std::string& path, const std::string& pem) {
  Key key = ReadPemPrivateKey(pem);
  if (!key)
    throw TlsFileError("--tls-key " + path + ": not an unencrypted PEM private key (" +
                       OpenSslError() + ")");
  return key;
}

std::string HostOf(std::string_view listen) {
  const std::size_t colon = listen.rfind(':');
  std::string_view host = colon == std::string_view::npos ? listen : listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  return std::string(host);
}

}  // namespace

TlsPems ReadTlsFiles(const TlsFiles& files) {
  TlsPems pems{ReadFile("--tls-cert", files.cert), ReadFile("--tls-key", files.key), ""};
  const std::vector<Cert> chain = ParseCertificates("--tls-cert", files.cert, pems.cert_chain);
  const Key key = ParseKey(files.key, pems.private_key);
  if (X509_check_private_key(chain.front().get(), key.get()) != 1) {
    ERR_clear_error();
    throw TlsFileError("--tls-key " + files.key + " does not belong to the certificate in " +
                       "--tls-cert " + files.cert);
  }
  if (!files.client_ca.empty()) {
    pems.client_ca = ReadFile("--tls-client-ca", files.client_ca);
    ParseCertificates("--tls-client-ca", files.client_ca, pems.client_ca);
  }
  return pems;
}

bool IsLoopbackListenAddress(std::string_view listen) {
  if (listen.starts_with("unix:")) return true;
  const std::string host = HostOf(listen);
  if (strcasecmp(host.c_str(), "localhost") == 0) return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, host.c_str(), &v6) != 1) return false;
  if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
  return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
}

// gRPC's SSL server credentials with a certificate config fetcher: gRPC asks
// the fetcher at every new connection's handshake and rebuilds its handshaker
// when told the config changed. That is the C API's own mechanism for
// replacing certificates without a restart; grpc++ 1.51 wraps no such
// credentials, so this class does, as grpc++'s own credentials do.
class ReloadingServerCredentials final : public grpc::ServerCredentials {
 public:
  explicit ReloadingServerCredentials(ServerTls& tls) : tls_(tls) {}

  void SetAuthMetadataProcessor(const std::shared_ptr<grpc::AuthMetadataProcessor>&) override {
    throw std::logic_error("ServerTls credentials do not support auth metadata processors");
  }

 private:
  int AddPortToServer(const std::string& addr, grpc_server* server) override {
    ServerTls::PortState& port = tls_.AddPort();
    grpc_ssl_server_credentials_options* options =
        grpc_ssl_server_credentials_create_options_using_config_fetcher(
            tls_.requires_client_cert() ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                                        : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE,
            &Fetch, &port);
    grpc_server_credentials* credentials = grpc_ssl_server_credentials_create_with_options(options);
    const int bound = grpc_server_add_http2_port(server, addr.c_str(), credentials);
    grpc_server_credentials_release(credentials);
    return bound;
  }

  static grpc_ssl_certificate_config_reload_status Fetch(
      void* user_data, grpc_ssl_server_certificate_config** config) {
    auto& port = *static_cast<ServerTls::PortState*>(user_data);
    TlsPems pems;
    if (!port.tls->TakeIfChanged(port, pems)) return GRPC_SSL_CERTIFICATE_CONFIG_RELOAD_UNCHANGED;
    const grpc_ssl_pem_key_cert_pair pair{pems.private_key.c_str(), pems.cert_chain.c_str()};
    // gRPC 1.51 aborts on a fetched config without root certificates even
    // when it asks clients for no certificate, and then never uses them; the
    // server's own chain stands in.
    const std::string& roots = pems.client_ca.empty() ? pems.cert_chain : pems.client_ca;
    *config = grpc_ssl_server_certificate_config_create(roots.c_str(), &pair, 1);
    return GRPC_SSL_CERTIFICATE_CONFIG_RELOAD_NEW;
  }

  ServerTls& tls_;
};

ServerTls::ServerTls(TlsFiles files) : files_(std::move(files)), pems_(ReadTlsFiles(files_)) {}

TlsPems ServerTls::Current() const {
  std::lock_guard lock(mutex_);
  return pems_;
}

void ServerTls::Reload() {
  std::lock_guard reload_lock(reload_mutex_);
  TlsPems pems = ReadTlsFiles(files_);
  {
    std::lock_guard lock(mutex_);
    pems_ = pems;
    ++generation_;
  }
  for (const ReloadCallback& callback : callbacks_) callback(pems);
}

void ServerTls::OnReload(ReloadCallback callback) {
  std::lock_guard reload_lock(reload_mutex_);
  callbacks_.push_back(std::move(callback));
}

std::shared_ptr<grpc::ServerCredentials> ServerTls::GrpcCredentials() {
  return std::make_shared<ReloadingServerCredentials>(*this);
}

ServerTls::PortState& ServerTls::AddPort() {
  std::lock_guard lock(mutex_);
  return ports_.emplace_back(PortState{this});
}

bool ServerTls::TakeIfChanged(PortState& port, TlsPems& pems) {
  std::lock_guard lock(mutex_);
  if (port.delivered == generation_) return false;
  port.delivered = generation_;
  pems = pems_;
  return true;
}

}  // namespace sightline::server
