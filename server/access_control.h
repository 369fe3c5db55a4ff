#pragma once
// Who is calling, and may they: every sightline.v1 handler starts with
// AccessControl::Check, the one check it repeats. It reads the bearer token from the call's
// `authorization` metadata (gRPC, or the HTTP gateway passing the header
// on), verifies it against the store and checks the role the method needs
// (auth/access_policy.h). Verified tokens are cached briefly, so a call costs
// one hash and a map lookup; a revocation through this server takes effect
// at once, one through another replica within the cache's lifetime.

#include <grpcpp/server_context.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <string_view>

#include "server/rate_limiter.h"
#include "sightline/v1/admin.pb.h"
#include "sightline/v1/store_export.pb.h"
#include "storage/model_store.h"

namespace sightline::server {

// The namespace every call works in when auth is off.
inline constexpr std::string_view kOpenNamespace = storage::kDefaultNamespace;

struct Caller {
  std::string token_id;  // empty when auth is off
  v1::Role role = v1::ROLE_UNSPECIFIED;
  std::string space;  // the namespace ("namespace" is a keyword)
  // Whose tokens it may manage: its namespace's, or every namespace's (a
  // token of auth::kAllNamespaces, and every caller when auth is off).
  bool all_namespaces = false;
  // The detector noise the token declares (none when auth is off).
  v1::DetectorNoise detector_noise;

  bool Administers(std::string_view token_space) const {
    return all_namespaces || token_space == space;
  }
};

class AccessControl {
 public:
  struct Options {
    bool enabled = true;
    // How long a verified token is trusted without reading the store again:
    // the longest a revocation through another replica takes to bite.
    std::chrono::milliseconds cache_lifetime{1000};
    // Requests per second and burst allowed to each token; none with auth off,
    // where callers have no identity.
    RateLimiter::Options rate;
    // Failed authentications per second and burst allowed to one client
    // address; beyond, its calls are refused before any token is looked at.
    RateLimiter::Options failures;
  };

  AccessControl(storage::ModelStore& store, Options options);

  // Fills `caller` and returns OK if the call may go on. UNAUTHENTICATED if
  // it has no token, a malformed, unknown or revoked one, or the wrong key
  // (unknown and wrong key alike: ids cannot be told by the answer);
  // RESOURCE_EXHAUSTED if its address failed too often;
  // PERMISSION_DENIED if the token's role may not call the call's method
  // (as RpcInterceptor tagged it; auth/access_policy.h has the roles), or if
  // a token of all namespaces calls anything but AdminService;
  // RESOURCE_EXHAUSTED if the token is over its request rate; UNAVAILABLE if
  // the store cannot be asked; INTERNAL for a method without an access rule.
  // With auth off every call is an admin's in kOpenNamespace, managing the
  // tokens of every namespace.
  grpc::Status Check(const grpc::ServerContext& context, Caller& caller);

  // Forgets a token revoked through this server, so its next use is refused.
  void Forget(std::string_view token_id);

  bool enabled() const { return options_.enabled; }

 private:
  struct Cached {
    v1::StoredToken token;
    std::chrono::steady_clock::time_point fetched;
  };
  // The stored token `id`, from the cache while it is fresh; a stale one
  // while another caller reads it again, or while the store is unreachable.
  storage::StatusOr<v1::StoredToken> Lookup(const std::string& id);

  storage::ModelStore& store_;
  const Options options_;
  RateLimiter rate_;
  RateLimiter failures_;  // by client address
  std::mutex mutex_;
  std::map<std::string, Cached, std::less<>> cache_;  // guarded by mutex_
  std::set<std::string, std::less<>> refreshing_;     // ids being read; guarded by mutex_
  uint64_t generation_ = 0;                           // counts Forget calls; guarded by mutex_
};

}  // namespace sightline::server
