# One call through a generic stub, as bytes: the HTTP gateway's way to its
# own gRPC server; the integration tests call the API the same way.
add_library(sightline_forwarded_call forwarded_call.cc)
target_include_directories(sightline_forwarded_call PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_forwarded_call PUBLIC gRPC::grpc++ PRIVATE sightline_warnings)

# The HTTP/JSON port: its sockets and time limits, its strict reading of
# request heads and chunked bodies, what it admits, the forwarding of API
# calls to the gRPC server, and the web console's files (console/). A
# library of its own so that its fuzz targets need not build the whole
# server.
add_library(sightline_http_gateway
  http_admission.cc
  http_chunks.cc
  http_gateway.cc
  http_head.cc
  http_listener.cc
  http_stream.cc
  metrics.cc)
target_include_directories(sightline_http_gateway PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_http_gateway
  PUBLIC sightline_requests sightline_forwarded_call gRPC::grpc++ PkgConfig::HTTPLIB OpenSSL::SSL
  PRIVATE sightline_console_assets nlohmann_json::nlohmann_json Threads::Threads sightline_warnings)

# sightlined: gRPC services around core/ and storage/.
add_library(sightline_server
  access_control.cc
  admin_service.cc
  call_budget.cc
  demonstration_service.cc
  environment_cache.cc
  environment_service.cc
  https_identity.cc
  job_runner.cc
  logger.cc
  metered_model_store.cc
  model_cache.cc
  model_service.cc
  next_view.cc
  pem.cc
  planning_pool.cc
  process_memory.cc
  rate_limiter.cc
  recognize_categories.cc
  recognition_service.cc
  rpc_interceptor.cc
  search_service.cc
  server_options.cc
  sightlined.cc
  stream_guard.cc
  tls_credentials.cc)
target_include_directories(sightline_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_server
  PUBLIC sightline_core sightline_convert sightline_requests sightline_storage sightline_auth
         sightline_forwarded_call sightline_http_gateway
         sightline_proto
         gRPC::grpc++ nlohmann_json::nlohmann_json
  PRIVATE sightline_formats gRPC::grpc gRPC::grpc++_reflection OpenSSL::SSL OpenSSL::Crypto
          PkgConfig::HTTPLIB CLI11::CLI11 Threads::Threads sightline_warnings)

# main: flags -> ServerOptions -> Sightlined, then wait for a signal.
add_executable(sightlined server_main.cc)
target_link_libraries(sightlined PRIVATE sightline_server sightline_warnings)
install(TARGETS sightlined RUNTIME DESTINATION bin)
