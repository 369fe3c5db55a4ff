#pragma once
// The ObjectRef the client tests build models and requests from.

#include <string>

#include "sightline/v1/types.pb.h"

namespace sightline::cli::testing {

inline v1::ObjectRef Ref(const std::string& type, const std::string& id) {
  v1::ObjectRef ref;
  ref.set_type(type);
  ref.set_id(id);
  return ref;
}

}  // namespace sightline::cli::testing
