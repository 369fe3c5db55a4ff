#pragma once
// Which role each RPC needs: one table for the whole API (docs/security.md
// shows it). Roles are ordered: a trainer may do all a robot may, an admin
// all a trainer may.

#include <optional>
#include <string_view>

#include "sightline/v1/admin.pb.h"

namespace sightline::auth {

// The namespace of a token that administers the tokens of every namespace
// and reads or changes no data. Only the store makes one (`sightline admin
// token create --all-namespaces --store`), so no namespace's admin can.
inline constexpr std::string_view kAllNamespaces = "*";

// Whether `method` is one of AdminService's, the only ones a token of
// kAllNamespaces may call.
bool ManagesTokens(std::string_view method);

// The least role that may call `method`, named as gRPC names it
// ("/sightline.v1.ModelService/Learn"); nullopt for a method the table does
// not know (every sightline.v1 method is in it: a test walks them all).
std::optional<v1::Role> RequiredRole(std::string_view method);

// Whether a token of role `held` may call a method that needs `required`.
bool Allows(v1::Role held, v1::Role required);

// "robot", "trainer", "admin" (and "unspecified"), as the CLI and the docs
// name them.
std::string_view RoleName(v1::Role role);

}  // namespace sightline::auth
