#pragma once
// PEM certificates and keys as owned OpenSSL objects, for the TLS checks of
// the gRPC port (tls_credentials) and the HTTPS port's contexts
// (https_identity).

#include <openssl/evp.h>
#include <openssl/x509.h>

#include <memory>
#include <string>
#include <vector>

namespace sightline::server {

struct X509Free {
  void operator()(X509* cert) const { X509_free(cert); }
};
struct KeyFree {
  void operator()(EVP_PKEY* key) const { EVP_PKEY_free(key); }
};
using Cert = std::unique_ptr<X509, X509Free>;
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;

// Every certificate in `pem`, in order. `complete` tells whether reading
// ended at the end of the data rather than at a broken block; when it did
// not, OpenSSL's error queue still holds why.
std::vector<Cert> ReadPemCertificates(const std::string& pem, bool& complete);

// The unencrypted private key in `pem`, or null (the error queue says why).
// Never prompts for a passphrase.
Key ReadPemPrivateKey(const std::string& pem);

}  // namespace sightline::server
