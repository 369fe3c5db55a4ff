#include "storage/grpc_status.h"

namespace sightline::storage {

grpc::Status ToGrpc(const Status& status) {
  switch (status.code()) {
    case Code::kOk:
      return grpc::Status::OK;
    case Code::kNotFound:
      return {grpc::StatusCode::NOT_FOUND, status.message()};
    case Code::kAlreadyExists:
      return {grpc::StatusCode::ALREADY_EXISTS, status.message()};
    case Code::kInvalidArgument:
      return {grpc::StatusCode::INVALID_ARGUMENT, status.message()};
    case Code::kFailedPrecondition:
      return {grpc::StatusCode::FAILED_PRECONDITION, status.message()};
    case Code::kAborted:
      return {grpc::StatusCode::ABORTED, status.message()};
    case Code::kUnavailable:
      return {grpc::StatusCode::UNAVAILABLE, status.message()};
    case Code::kDataLoss:
      return {grpc::StatusCode::DATA_LOSS, status.message()};
    case Code::kInternal:
      break;
  }
  return {grpc::StatusCode::INTERNAL, status.message()};
}

}  // namespace sightline::storage
