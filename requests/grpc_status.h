#pragma once
// Storage errors as gRPC statuses: the only translation between the two,
// for the server's answers and the CLI's direct store commands (admin).

#include <grpcpp/support/status.h>

#include "storage/status.h"

namespace sightline::requests {

// Found by argument-dependent lookup: ToGrpc(store.Get(...).status()).
grpc::Status ToGrpc(const storage::Status& status);

}  // namespace sightline::requests
