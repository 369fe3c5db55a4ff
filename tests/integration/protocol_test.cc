// The parts of the API that are not Sightline's own logic: the standard gRPC
// health checking and server reflection services.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/descriptor_database.h>

#include <set>

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "tests/integration/integration_fixture.h"

namespace sightline::integration {
namespace {

using Protocol = ServerTest;

TEST_F(Protocol, HealthCheckReportsServingAndNotFoundForAnUnknownService) {
  auto health = grpc::health::v1::Health::NewStub(channel());
  {
    grpc::ClientContext context;
    SetDeadline(context);
    grpc::health::v1::HealthCheckRequest request;  // "": the server as a whole
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status = health->Check(&context, request, &response);
    ASSERT_TRUE(status.ok()) << StatusText(status);
    EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  }
  {
    grpc::ClientContext context;
    SetDeadline(context);
    grpc::health::v1::HealthCheckRequest request;
    request.set_service("no.such.Service");
    grpc::health::v1::HealthCheckResponse response;
    EXPECT_EQ(health->Check(&context, request, &response).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
}

class Reflection {
 public:
  explicit Reflection(std::shared_ptr<grpc::Channel> channel)
      : stub_(grpc::reflection::v1alpha::ServerReflection::NewStub(std::move(channel))) {
    SetDeadline(context_);
    stream_ = stub_->ServerReflectionInfo(&context_);
  }
  ~Reflection() {
    stream_->WritesDone();
    stream_->Finish();
  }

  grpc::reflection::v1alpha::ServerReflectionResponse Ask(
      const grpc::reflection::v1alpha::ServerReflectionRequest& request) {
    grpc::reflection::v1alpha::ServerReflectionResponse response;
    EXPECT_TRUE(stream_->Write(request));
    EXPECT_TRUE(stream_->Read(&response));
    return response;
  }

 private:
  std::unique_ptr<grpc::reflection::v1alpha::ServerReflection::Stub> stub_;
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReaderWriter<grpc::reflection::v1alpha::ServerReflectionRequest,
                                           grpc::reflection::v1alpha::ServerReflectionResponse>>
      stream_;
};

TEST_F(Protocol, ReflectionListsEverySightlineServiceAndServesTheApiWeCompileAgainst) {
  Reflection reflection(channel());
  grpc::reflection::v1alpha::ServerReflectionRequest list;
  list.set_list_services("");
  const auto listed = reflection.Ask(list);
  ASSERT_TRUE(listed.has_list_services_response()) << listed.ShortDebugString();
  std::set<std::string> services;
  for (const auto& service : listed.list_services_response().service())
    services.insert(service.name());
  for (const char* expected :
       {"sightline.v1.DemonstrationService", "sightline.v1.ModelService",
        "sightline.v1.RecognitionService", "sightline.v1.EnvironmentService",
        "sightline.v1.SearchService", "sightline.v1.AdminService", "grpc.health.v1.Health"}) {
    EXPECT_TRUE(services.contains(expected))
        << expected << " not listed: " << listed.ShortDebugString();
  }

  // The file defining RecognitionService, with its dependencies, describes
  // exactly the service this test binary was compiled with.
  grpc::reflection::v1alpha::ServerReflectionRequest symbol;
  symbol.set_file_containing_symbol("sightline.v1.RecognitionService");
  const auto files = reflection.Ask(symbol);
  ASSERT_TRUE(files.has_file_descriptor_response()) << files.ShortDebugString();
  google::protobuf::SimpleDescriptorDatabase database;
  for (const std::string& bytes : files.file_descriptor_response().file_descriptor_proto()) {
    google::protobuf::FileDescriptorProto file;
    ASSERT_TRUE(file.ParseFromString(bytes));
    database.Add(file);
  }
  // The first answer on a stream carries every transitive dependency.
  google::protobuf::DescriptorPool pool(&database);
  const google::protobuf::ServiceDescriptor* served =
      pool.FindServiceByName("sightline.v1.RecognitionService");
  ASSERT_NE(served, nullptr);
  const google::protobuf::ServiceDescriptor* compiled =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(
          "sightline.v1.RecognitionService");
  ASSERT_NE(compiled, nullptr);
  ASSERT_EQ(served->method_count(), compiled->method_count());
  for (int i = 0; i < compiled->method_count(); ++i) {
    EXPECT_EQ(served->method(i)->name(), compiled->method(i)->name());
    EXPECT_EQ(served->method(i)->input_type()->full_name(),
              compiled->method(i)->input_type()->full_name());
    EXPECT_EQ(served->method(i)->output_type()->full_name(),
              compiled->method(i)->output_type()->full_name());
  }
  google::protobuf::FileDescriptorProto served_file, compiled_file;
  served->file()->CopyTo(&served_file);
  compiled->file()->CopyTo(&compiled_file);
  EXPECT_EQ(served_file.DebugString(), compiled_file.DebugString());

  grpc::reflection::v1alpha::ServerReflectionRequest unknown;
  unknown.set_file_containing_symbol("sightline.v1.NoSuchService");
  const auto error = reflection.Ask(unknown);
  ASSERT_TRUE(error.has_error_response()) << error.ShortDebugString();
  EXPECT_EQ(error.error_response().error_code(), static_cast<int>(grpc::StatusCode::NOT_FOUND));
}

}  // namespace
}  // namespace sightline::integration
