#pragma once
// One call of any gRPC method by name with serialized messages, through the
// generic stub. Every step waits for its completion, so a call needs no
// thread of its own. Used by the HTTP gateway to reach the gRPC server:
// ForwardedCall for streams, ForwardUnary for the rest.

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sightline::server {

class ForwardedCall {
 public:
  using Metadata = std::vector<std::pair<std::string, std::string>>;

  // Starts the call of `method` ("/sightline.v1.ModelService/Learn").
  ForwardedCall(grpc::GenericStub& stub, const std::string& method, const Metadata& metadata,
                std::chrono::system_clock::time_point deadline =
                    std::chrono::system_clock::time_point::max());
  // Cancels the call if it has not finished.
  ~ForwardedCall();
  ForwardedCall(const ForwardedCall&) = delete;
  ForwardedCall& operator=(const ForwardedCall&) = delete;

  // Sends one request message; false once the call is over (Finish tells why).
  bool Write(const std::string& bytes);
  // No more requests.
  void WritesDone();
  // The next response message; false at the end of the stream.
  bool Read(std::string& bytes);
  // The call's status; call once, after the last Read.
  grpc::Status Finish();
  void Cancel() { context_.TryCancel(); }

 private:
  bool Next();

  grpc::ClientContext context_;
  grpc::CompletionQueue queue_;
  std::unique_ptr<grpc::GenericClientAsyncReaderWriter> call_;
  bool open_ = false;
  bool finished_ = false;
};

// One unary call of `method`: `request` sent, the answer (`response`) and the
// status awaited in a single completion, not the five steps of a stream.
grpc::Status ForwardUnary(grpc::GenericStub& stub, const std::string& method,
                          const ForwardedCall::Metadata& metadata,
                          std::chrono::system_clock::time_point deadline,
                          const std::string& request, std::string& response);

}  // namespace sightline::server
