#pragma once
// The server's TLS identity: the certificate chain, private key and optional
// client CA given by --tls-cert, --tls-key and --tls-client-ca, checked with
// OpenSSL before anything uses them and re-read as a whole on Reload (SIGHUP).
// The gRPC port takes them through GrpcCredentials(); other listeners (HTTPS)
// read Current() and register OnReload.

#include <grpcpp/security/server_credentials.h>

#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::server {

// The files named by the flags.
struct TlsFiles {
  std::string cert;       // --tls-cert: PEM certificate chain, the server's own first
  std::string key;        // --tls-key: PEM private key of that certificate (unencrypted)
  std::string client_ca;  // --tls-client-ca: PEM CA certificates; empty: no client certificates
};

// What the files held when they were last read and found valid.
struct TlsPems {
  std::string cert_chain;
  std::string private_key;
  std::string client_ca;  // empty without mTLS
};

// A file that cannot be read or does not hold what its flag asks for;
// what() names the flag and the file.
class TlsFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads the files and checks them: each readable, the certificates and the key
// parse as PEM, the key belongs to the first certificate, the client CA file
// (if named) holds at least one certificate. Throws TlsFileError.
TlsPems ReadTlsFiles(const TlsFiles& files);

// Whether a listen address (host:port, [v6]:port, unix:path) can only be
// reached from this host: 127.0.0.0/8, ::1, localhost, or a unix socket.
bool IsLoopbackListenAddress(std::string_view listen);

class ServerTls {
 public:
  using ReloadCallback = std::function<void(const TlsPems&)>;

  // Reads and checks the files (ReadTlsFiles); throws TlsFileError.
  explicit ServerTls(TlsFiles files);
  ServerTls(const ServerTls&) = delete;
  ServerTls& operator=(const ServerTls&) = delete;

  // Whether clients must present a certificate signed by the client CA (mTLS).
  // Fixed at construction: a reload changes the CA, never whether one is asked.
  bool requires_client_cert() const { return !files_.client_ca.empty(); }

  // The PEMs in use now.
  TlsPems Current() const;

  // Re-reads and checks the files. Valid: they become Current(), new
  // connections get them, and every registered callback is called with them
  // (on the calling thread). Invalid: nothing changes and TlsFileError is
  // thrown.
  void Reload();

  // `callback` runs after each successful Reload from then on.
  void OnReload(ReloadCallback callback);

  // Server credentials for one listening port: TLS 1.2+, with mTLS
  // request-require-and-verify when requires_client_cert(). The handshake of
  // each new connection takes Current(), so a Reload applies to connections
  // accepted after it; open connections keep the certificate they started with.
  // This object must outlive the grpc::Server. Auth metadata processors are
  // not supported (SetAuthMetadataProcessor throws std::logic_error).
  std::shared_ptr<grpc::ServerCredentials> GrpcCredentials();

 private:
  friend class ReloadingServerCredentials;
  // The reload generation one gRPC port last took, so its handshaker is
  // rebuilt only after a change.
  struct PortState {
    ServerTls* tls;
    std::uint64_t delivered = 0;
  };
  PortState& AddPort();
  // The current PEMs if they changed since `port` last took them.
  bool TakeIfChanged(PortState& port, TlsPems& pems);

  const TlsFiles files_;
  mutable std::mutex mutex_;
  TlsPems pems_;                           // guarded by mutex_
  std::uint64_t generation_ = 1;           // guarded by mutex_; counts successful loads
  std::list<PortState> ports_;             // guarded by mutex_; stable addresses for gRPC
  std::mutex reload_mutex_;                // one Reload at a time, callbacks in order
  std::vector<ReloadCallback> callbacks_;  // guarded by reload_mutex_
};

}  // namespace sightline::server
