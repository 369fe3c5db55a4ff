#include "server/forwarded_call.h"

namespace sightline::server {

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
  if (!Next()) return false;
  std::vector<grpc::Slice> slices;
  if (!buffer.Dump(&slices).ok()) return false;
  bytes.clear();
  for (const grpc::Slice& s : slices)
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  return true;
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

}  // namespace sightline::server
