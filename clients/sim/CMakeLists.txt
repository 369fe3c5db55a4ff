# sightline-sim, the reference robot client (docs/sim.md). It talks to the
# server only through the public API and links none of server/; of core/ it
# uses the direct search's hypotheses (core/search/direct_search.h), which
# the robot keeps itself.
# Everything but main() is a library so tests/sim can test it.
add_library(sightline_sim STATIC
  geometry.cc
  occupancy_grid.cc
  world.cc
  perception.cc
  robot.cc
  episode.cc
  coverage_plan.cc
  direct_plan.cc
  search_goal.cc
  server_client.cc
  strategy.cc
  strategy_coverage.cc
  strategy_asr.cc
  strategy_direct.cc
  report.cc
  picture.cc
  visibility.cc
  run.cc)
target_include_directories(sightline_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_sim
  PUBLIC sightline_channel sightline_proto sightline_formats sightline_core sightline_convert gRPC::grpc++ protobuf::libprotobuf CLI11::CLI11
         Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE sightline_warnings)

add_executable(sightline-sim main.cc)
target_link_libraries(sightline-sim PRIVATE sightline_sim sightline_warnings)
install(TARGETS sightline-sim RUNTIME DESTINATION bin)
