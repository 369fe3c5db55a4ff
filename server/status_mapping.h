#pragma once
// Storage errors as gRPC statuses: the only translation between the two.

#include <grpcpp/support/status.h>

#include "storage/status.h"

namespace sightline::server {

grpc::Status ToGrpc(const storage::Status& status);

}  // namespace sightline::server
