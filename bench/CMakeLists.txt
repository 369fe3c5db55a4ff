# Benchmarks (bench/RESULTS.md has the figures and how they were made).
# They read the real data (../shared/data or $SIGHTLINE_DATA_DIR) and, without
# it, say so and exit 0: a bench is not a test.
add_library(sightline_bench_data INTERFACE)
target_include_directories(sightline_bench_data INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_bench_data INTERFACE sightline_core sightline_convert sightline_formats sightline_build_paths)

add_executable(recognition_bench recognition_bench.cc)
target_link_libraries(recognition_bench PRIVATE sightline_bench_data benchmark::benchmark sightline_warnings)

add_executable(peer_comparison peer_comparison.cc)
target_link_libraries(peer_comparison PRIVATE sightline_bench_data CLI11::CLI11 sightline_warnings)

add_executable(grpc_load grpc_load.cc)
target_link_libraries(grpc_load PRIVATE
  sightline_bench_data sightline_channel sightline_proto sightline_requests gRPC::grpc++
  PkgConfig::HTTPLIB CLI11::CLI11
  Threads::Threads sightline_warnings)

add_executable(topology_selection_bench topology_selection_bench.cc)
target_link_libraries(topology_selection_bench PRIVATE sightline_bench_data CLI11::CLI11 sightline_warnings)

add_executable(nbv_bench nbv_bench.cc)
target_link_libraries(nbv_bench PRIVATE sightline_bench_data benchmark::benchmark sightline_warnings)

add_executable(prediction_accuracy prediction_accuracy.cc)
target_link_libraries(prediction_accuracy PRIVATE sightline_bench_data CLI11::CLI11 sightline_warnings)

add_executable(prediction_bench prediction_bench.cc)
target_link_libraries(prediction_bench PRIVATE sightline_bench_data benchmark::benchmark sightline_warnings)

add_executable(robustness_bench robustness_bench.cc)
target_link_libraries(robustness_bench PRIVATE sightline_bench_data CLI11::CLI11 sightline_warnings)

add_executable(http_json_bench http_json_bench.cc)
target_link_libraries(http_json_bench PRIVATE
  sightline_bench_data sightline_requests benchmark::benchmark sightline_warnings)

add_executable(learning_scale_bench learning_scale_bench.cc)
target_link_libraries(learning_scale_bench PRIVATE sightline_bench_data CLI11::CLI11 sightline_warnings)

add_executable(learning_bounds_bench learning_bounds_bench.cc)
target_link_libraries(learning_bounds_bench PRIVATE
  sightline_core sightline_server CLI11::CLI11 sightline_warnings)
