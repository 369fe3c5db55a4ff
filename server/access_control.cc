#include "server/access_control.h"

#include <algorithm>
#include <optional>
#include <utility>

#include "auth/access_policy.h"
#include "auth/token_secret.h"
#include "requests/grpc_status.h"
#include "server/rpc_interceptor.h"

namespace sightline::server {
namespace {

// Cached tokens beyond this are dropped wholesale: a flood of distinct valid
// tokens cannot grow the cache without bound.
constexpr std::size_t kMaxCachedTokens = 10000;

grpc::Status Unauthenticated(const std::string& why) {
  return {
      grpc::StatusCode::UNAUTHENTICATED,
      why + " (send \"authorization: Bearer <token>\"; sightline admin token create makes one)"};
}

// The bearer secret of the call, if it sent one.
std::optional<std::string_view> BearerSecret(const grpc::ServerContext& context) {
  const auto& metadata = context.client_metadata();
  const auto found = metadata.find("authorization");
  if (found == metadata.end()) return std::nullopt;
  const std::string_view value(found->second.data(), found->second.size());
  constexpr std::string_view kScheme = "Bearer ";
  if (!value.starts_with(kScheme)) return std::string_view{};
  return value.substr(kScheme.size());
}

std::string Number(double value) {
  std::string text = std::to_string(value);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.back() == '.') text.pop_back();
  return text;
}

std::string RateExceeded(const std::string& token_id, const RateLimiter::Options& rate) {
  return "rate limit: token " + token_id + " sent more than " + Number(rate.per_second) +
         " requests per second (--rate-limit; bursts of " + Number(std::max(1.0, rate.burst)) +
         ", --rate-burst); retry later";
}

grpc::Status TooManyFailures(const std::string& address, const RateLimiter::Options& failures) {
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          std::string(kAuthorizationPrefix) + "more than " + Number(std::max(1.0, failures.burst)) +
              " failed tokens from " + address + " (then " + Number(failures.per_second) +
              " a second, --auth-failure-rate, --auth-failure-burst); retry later"};
}

}  // namespace

AccessControl::AccessControl(storage::ModelStore& store, Options options)
    : store_(store), options_(options), rate_(options.rate), failures_(options.failures) {}

grpc::Status AccessControl::Check(const grpc::ServerContext& context, Caller& caller) {
  const std::string_view method = CalledMethod(context);
  const std::optional<v1::Role> required = auth::RequiredRole(method);
  if (!required.has_value()) {
    return {grpc::StatusCode::INTERNAL, "no access rule for " + std::string(method)};
  }
  if (!options_.enabled) {
    caller = Caller{"", v1::ROLE_ADMIN, std::string(kOpenNamespace), true, {}};
    return grpc::Status::OK;
  }
  const std::string address = ClientAddress(context);
  const auto now = std::chrono::steady_clock::now();
  if (failures_.Exhausted(address, now)) return TooManyFailures(address, options_.failures);
  auto refuse = [&](const std::string& why) {
    failures_.Admit(address, now);
    return Unauthenticated(std::string(kAuthorizationPrefix) + why);
  };
  const std::optional<std::string_view> secret = BearerSecret(context);
  if (!secret.has_value()) return refuse("no token");
  const std::optional<auth::PresentedSecret> presented = auth::ParseSecret(*secret);
  if (!presented.has_value()) return refuse("not a Sightline token (\"sl_<id>_<key>\")");
  storage::StatusOr<v1::StoredToken> stored = Lookup(presented->id);
  if (!stored.ok() && stored.status().code() != storage::Code::kNotFound)
    return requests::ToGrpc(stored.status());
  // An unknown id costs the same hash as a wrong key, and reads the same.
  const bool known = stored.ok();
  if (!auth::KeyMatches(presented->key, known ? stored->salt() : std::string(16, '\0'),
                        known ? stored->key_sha256() : std::string(32, '\0')) ||
      !known) {
    return refuse("token " + presented->id + " not accepted (no such token, or the wrong key)");
  }
  const v1::Token& token = stored->token();
  if (token.revoked()) return refuse("token " + token.id() + " is revoked");
  if (!rate_.Admit(token.id(), std::chrono::steady_clock::now())) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, RateExceeded(token.id(), options_.rate)};
  }
  if (!auth::Allows(token.role(), *required)) {
    return {grpc::StatusCode::PERMISSION_DENIED,
            std::string(method) + " needs role " + std::string(auth::RoleName(*required)) +
                "; token " + token.id() + " has role " + std::string(auth::RoleName(token.role()))};
  }
  const bool all_namespaces = token.namespace_() == auth::kAllNamespaces;
  if (all_namespaces && !auth::ManagesTokens(method)) {
    return {grpc::StatusCode::PERMISSION_DENIED,
            std::string(method) + ": token " + token.id() +
                " manages the tokens of all namespaces and works in none; call it with a token "
                "of the namespace"};
  }
  caller =
      Caller{token.id(), token.role(), token.namespace_(), all_namespaces, token.detector_noise()};
  return grpc::Status::OK;
}

storage::StatusOr<v1::StoredToken> AccessControl::Lookup(const std::string& id) {
  const auto now = std::chrono::steady_clock::now();
  uint64_t generation = 0;
  {
    std::lock_guard lock(mutex_);
    const auto found = cache_.find(id);
    if (found != cache_.end()) {
      // One caller at a time reads a token again; so a slow or hung store
      // holds up one call, not every call of the robot.
      if (now - found->second.fetched < options_.cache_lifetime || refreshing_.contains(id))
        return found->second.token;
    }
    refreshing_.insert(id);
    generation = generation_;
  }
  storage::StatusOr<v1::StoredToken> stored = store_.GetToken(id);
  std::lock_guard lock(mutex_);
  refreshing_.erase(id);
  if (!stored.ok()) {
    // A token verified before the store became unreachable stays good until
    // it is back (a revocation through another replica cannot be learnt
    // meanwhile; one through this replica has removed it from the cache).
    if (const auto found = cache_.find(id);
        found != cache_.end() && stored.status().code() == storage::Code::kUnavailable)
      return found->second.token;
    return stored;
  }
  // A read that overlapped a revocation may predate it: answer this call
  // with it, but do not keep it.
  if (generation != generation_) return stored;
  if (cache_.size() >= kMaxCachedTokens) cache_.clear();
  cache_[id] = Cached{*stored, now};
  return stored;
}

void AccessControl::Forget(std::string_view token_id) {
  std::lock_guard lock(mutex_);
  ++generation_;
  if (const auto found = cache_.find(token_id); found != cache_.end()) cache_.erase(found);
}

}  // namespace sightline::server
