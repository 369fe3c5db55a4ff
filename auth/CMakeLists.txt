# Access: token secrets and the role each RPC needs. No I/O, no gRPC.
add_library(sightline_auth access_policy.cc token_secret.cc)
target_include_directories(sightline_auth PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_auth
  PUBLIC sightline_proto
  PRIVATE OpenSSL::Crypto sightline_warnings)
