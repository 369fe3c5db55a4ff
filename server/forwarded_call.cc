#include "server/forwarded_call.h"

namespace sightline::server {

namespace {

bool Append(grpc::ByteBuffer& buffer, std::string& bytes) {
  std::vector<grpc::Slice> slices;
  if (!buffer.Dump(&slices).ok()) return false;
  bytes.clear();
  for (const grpc::Slice& s : slices)
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  return true;
}

}  // namespace

ForwardedCall::ForwardedCall(grpc::GenericStub& stub, const std::string& method,
                             const Metadata& metadata,
                             std::chrono::system_clock::time_point deadline) {
  for (const auto& [key, value] : metadata) context_.AddMetadata(key, value);
  if (deadline != std::chrono::system_clock::time_point::max()) context_.set_deadline(deadline);
  call_ = stub.PrepareCall(&context_, method, &queue_);
  call_->StartCall(this);
  open_ = Next();
}

ForwardedCall::~ForwardedCall() {
  if (!finished_) {
    context_.TryCancel();
    Finish();
  }
  queue_.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (queue_.Next(&tag, &ok)) {
  }
}

bool ForwardedCall::Write(const std::string& bytes) {
  if (!open_) return false;
  grpc::Slice slice(bytes);
  grpc::ByteBuffer buffer(&slice, 1);
  call_->Write(buffer, this);
  return open_ = Next();
}

void ForwardedCall::WritesDone() {
  if (!open_) return;
  call_->WritesDone(this);
  Next();
}

bool ForwardedCall::Read(std::string& bytes) {
  grpc::ByteBuffer buffer;
  call_->Read(&buffer, this);
  return Next() && Append(buffer, bytes);
}

grpc::Status ForwardedCall::Finish() {
  grpc::Status status;
  call_->Finish(&status, this);
  Next();
  finished_ = true;
  return status;
}

bool ForwardedCall::Next() {
  void* tag = nullptr;
  bool ok = false;
  return queue_.Next(&tag, &ok) && ok;
}

grpc::Status ForwardUnary(grpc::GenericStub& stub, const std::string& method,
                          const ForwardedCall::Metadata& metadata,
                          std::chrono::system_clock::time_point deadline,
                          const std::string& request, std::string& response) {
  grpc::ClientContext context;
  for (const auto& [key, value] : metadata) context.AddMetadata(key, value);
  context.set_deadline(deadline);
  grpc::CompletionQueue queue;
  grpc::Slice slice(request);
  const grpc::ByteBuffer sent(&slice, 1);
  grpc::ByteBuffer answer;
  grpc::Status status;
  {
    auto call = stub.PrepareUnaryCall(&context, method, sent, &queue);
    call->StartCall();
    call->Finish(&answer, &status, &answer);
    void* tag = nullptr;
    bool ok = false;
    queue.Next(&tag, &ok);
  }
  queue.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (queue.Next(&tag, &ok)) {
  }
  if (status.ok() && !Append(answer, response))
    return {grpc::StatusCode::INTERNAL, "the server's answer could not be read"};
  return status;
}

}  // namespace sightline::server
