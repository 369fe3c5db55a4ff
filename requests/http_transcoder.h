#pragma once
// The HTTP/JSON face of the gRPC API: `POST /v1/<Service>/<Method>` names a
// method of package sightline.v1, bodies and answers are its messages in
// protobuf's JSON mapping, errors are the gRPC status as an HTTP status plus
// a JSON body. No I/O here: the gateway moves the bytes.

#include <google/protobuf/descriptor.h>
#include <grpcpp/support/status.h>

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "requests/validation.h"

namespace sightline::requests {

// The method `/v1/<Service>/<Method>` names; NOT_FOUND naming the path if
// there is none.
grpc::Status ResolveHttpMethod(std::string_view path,
                               const google::protobuf::MethodDescriptor*& method);

// "/sightline.v1.<Service>/<Method>", the name the gRPC server knows it by.
std::string GrpcMethodName(const google::protobuf::MethodDescriptor& method);

// The serialized request messages of one call: the body is one JSON object
// (empty means {}), or for a client-streaming method a JSON array of them.
// INVALID_ARGUMENT naming "body" or "body[i]" and what is wrong; a field of
// `counted` with too many elements, RESOURCE_EXHAUSTED as validation says it
// (OverLimitUncounted), refused at the first element too many.
grpc::Status JsonToRequests(const google::protobuf::MethodDescriptor& method, std::string_view body,
                            std::span<const CountedField> counted,
                            std::vector<std::string>& requests);

// One serialized response message as JSON (every field, default or not).
grpc::Status ResponseToJson(const google::protobuf::MethodDescriptor& method,
                            std::string_view response, std::string& json);

// One serialized response message, parsed (INTERNAL if it does not decode),
// and a message as JSON, as ResponseToJson writes it. For an answer too
// large to hold as JSON too, WriteJsonInPieces (requests/json_writer.h)
// writes the parsed message piece by piece.
grpc::Status ParseResponse(const google::protobuf::MethodDescriptor& method,
                           std::string_view response,
                           std::unique_ptr<google::protobuf::Message>& message);
grpc::Status MessageToJson(const google::protobuf::Message& message, std::string& json);

// The HTTP status of a gRPC code (google.rpc's mapping: 400, 401, 403, 404,
// 409, 429, 499, 500, 501, 503, 504).
int HttpStatusFor(grpc::StatusCode code);

// {"code": <gRPC code number>, "status": "<CODE_NAME>", "message": "..."}
std::string ErrorJson(const grpc::Status& status);

}  // namespace sightline::requests
