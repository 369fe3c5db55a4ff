#pragma once
// The HTTPS port's share of the server's TLS identity: an OpenSSL context
// whose every handshake takes the certificate, key and client CA that
// ServerTls holds at that moment, so a SIGHUP reload reaches new HTTPS
// connections as it reaches new gRPC ones.

#include <openssl/ssl.h>

#include <functional>
#include <memory>

#include "server/tls_credentials.h"

namespace sightline::server {

// For HttpGateway::Options::configure_tls. Registers with `tls` for reloads;
// `tls` must outlive the HTTPS server.
std::function<bool(SSL_CTX&)> HttpsContextSetup(ServerTls& tls);

}  // namespace sightline::server
