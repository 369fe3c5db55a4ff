#include "clients/sightline/demonstration_listing.h"

#include "clients/sightline/session.h"
#include "sightline/v1/demonstration.grpc.pb.h"

namespace sightline::cli {

std::vector<v1::Demonstration> ListAllDemonstrations(Session& session,
                                                     const std::string& category) {
  auto stub = v1::DemonstrationService::NewStub(session.Channel());
  std::vector<v1::Demonstration> all;
  v1::ListDemonstrationsRequest request;
  request.set_category(category);
  request.set_page_size(1000);
  do {
    grpc::ClientContext context;
    session.SetDeadline(context);
    v1::ListDemonstrationsResponse page;
    if (const auto status = stub->ListDemonstrations(&context, request, &page); !status.ok()) {
      throw RpcError(status);
    }
    for (auto& demonstration : *page.mutable_demonstrations()) {
      all.push_back(std::move(demonstration));
    }
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  return all;
}

}  // namespace sightline::cli
