#include "requests/grpc_status.h"

namespace sightline::requests {

grpc::Status ToGrpc(const storage::Status& status) {
  switch (status.code()) {
    case storage::Code::kOk:
      return grpc::Status::OK;
    case storage::Code::kNotFound:
      return {grpc::StatusCode::NOT_FOUND, status.message()};
    case storage::Code::kAlreadyExists:
      return {grpc::StatusCode::ALREADY_EXISTS, status.message()};
    case storage::Code::kInvalidArgument:
      return {grpc::StatusCode::INVALID_ARGUMENT, status.message()};
    case storage::Code::kFailedPrecondition:
      return {grpc::StatusCode::FAILED_PRECONDITION, status.message()};
    case storage::Code::kAborted:
      return {grpc::StatusCode::ABORTED, status.message()};
    case storage::Code::kUnavailable:
      return {grpc::StatusCode::UNAVAILABLE, status.message()};
    case storage::Code::kDataLoss:
      return {grpc::StatusCode::DATA_LOSS, status.message()};
    case storage::Code::kInternal:
      break;
  }
  return {grpc::StatusCode::INTERNAL, status.message()};
}

}  // namespace sightline::requests
