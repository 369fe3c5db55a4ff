#include "server/pem.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>

namespace sightline::server {

namespace {

struct BioFree {
  void operator()(BIO* bio) const { BIO_free(bio); }
};
using Bio = std::unique_ptr<BIO, BioFree>;

Bio MemoryBio(const std::string& text) {
  return Bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

// An encrypted key would make OpenSSL prompt on the terminal; refuse instead.
int NoPassphrase(char*, int, int, void*) { return -1; }

}  // namespace

std::vector<Cert> ReadPemCertificates(const std::string& pem, bool& complete) {
  Bio bio = MemoryBio(pem);
  std::vector<Cert> certs;
  while (X509* cert = PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr))
    certs.emplace_back(cert);
  // The loop ends at the end of the data (an expected "no start line") or at
  // a broken block.
  complete = ERR_GET_REASON(ERR_peek_last_error()) == PEM_R_NO_START_LINE;
  if (complete) ERR_clear_error();
  return certs;
}

Key ReadPemPrivateKey(const std::string& pem) {
  Bio bio = MemoryBio(pem);
  return Key(PEM_read_bio_PrivateKey(bio.get(), nullptr, NoPassphrase, nullptr));
}

}  // namespace sightline::server
