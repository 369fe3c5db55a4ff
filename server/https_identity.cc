#include "server/https_identity.h"

#include <openssl/err.h>
#include <openssl/x509.h>

#include <mutex>
#include <string>

#include "server/pem.h"

namespace sightline::server {

namespace {

struct StoreFree {
  void operator()(X509_STORE* store) const { X509_STORE_free(store); }
};

// The parsed PEMs, swapped whole on reload. ServerTls checked them already.
struct Identity {
  std::vector<Cert> chain;  // the server's own certificate first
  Key key;
  std::unique_ptr<X509_STORE, StoreFree> client_ca;  // null without mTLS

  static std::shared_ptr<const Identity> Parse(const TlsPems& pems) {
    auto identity = std::make_shared<Identity>();
    bool complete = false;
    identity->chain = ReadPemCertificates(pems.cert_chain, complete);
    identity->key = ReadPemPrivateKey(pems.private_key);
    if (!pems.client_ca.empty()) {
      identity->client_ca.reset(X509_STORE_new());
      for (const Cert& ca : ReadPemCertificates(pems.client_ca, complete))
        X509_STORE_add_cert(identity->client_ca.get(), ca.get());
    }
    ERR_clear_error();
    return identity;
  }
};

struct Shared {
  std::mutex mutex;
  std::shared_ptr<const Identity> current;

  std::shared_ptr<const Identity> Get() {
    std::lock_guard lock(mutex);
    return current;
  }
  void Set(std::shared_ptr<const Identity> identity) {
    std::lock_guard lock(mutex);
    current = std::move(identity);
  }
};

// Called by OpenSSL early in each handshake: give this connection the
// identity in force now.
int UseCurrentIdentity(SSL* ssl, void* arg) {
  const std::shared_ptr<const Identity> identity = static_cast<Shared*>(arg)->Get();
  if (!identity || identity->chain.empty() || !identity->key) return 0;
  if (SSL_use_certificate(ssl, identity->chain.front().get()) != 1) return 0;
  if (SSL_use_PrivateKey(ssl, identity->key.get()) != 1) return 0;
  SSL_clear_chain_certs(ssl);
  for (size_t i = 1; i < identity->chain.size(); ++i) {
    if (SSL_add1_chain_cert(ssl, identity->chain[i].get()) != 1) return 0;
  }
  if (identity->client_ca && SSL_set1_verify_cert_store(ssl, identity->client_ca.get()) != 1)
    return 0;
  return 1;
}

constexpr const char* kTls12Suites =
    "ECDHE-ECDSA-AES128-GCM-SHA256:ECDHE-ECDSA-AES256-GCM-SHA384:"
    "ECDHE-RSA-AES128-GCM-SHA256:ECDHE-RSA-AES256-GCM-SHA384";

}  // namespace

std::function<bool(SSL_CTX&)> HttpsContextSetup(ServerTls& tls) {
  // The SSL_CTX keeps a raw pointer to it; the returned function (kept by
  // the gateway for its lifetime) and the reload callback own it.
  auto shared = std::make_shared<Shared>();
  shared->Set(Identity::Parse(tls.Current()));
  tls.OnReload([shared](const TlsPems& pems) { shared->Set(Identity::Parse(pems)); });
  const bool mtls = tls.requires_client_cert();
  return [shared, mtls](SSL_CTX& context) {
    SSL_CTX_set_min_proto_version(&context, TLS1_2_VERSION);
    // On TLS 1.2 the suites the gRPC port accepts: forward-secret AEAD only
    // (every TLS 1.3 suite is).
    if (SSL_CTX_set_cipher_list(&context, kTls12Suites) != 1) return false;
    SSL_CTX_set_options(&context, SSL_OP_NO_COMPRESSION | SSL_OP_CIPHER_SERVER_PREFERENCE);
    SSL_CTX_set_cert_cb(&context, UseCurrentIdentity, shared.get());
    if (mtls) {
      SSL_CTX_set_verify(&context, SSL_VERIFY_PEER | SSL_VERIFY_FAIL_IF_NO_PEER_CERT, nullptr);
    }
    return true;
  };
}

}  // namespace sightline::server
