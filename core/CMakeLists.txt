# The algorithms: pure C++20 + Eigen. No I/O, no gRPC, no protobuf; threads only
# to evaluate topologies in parallel.
add_library(sightline_core
  heuristic_trainer.cc
  ism_tree_builder.cc
  learner.cc
  relation_topology.cc
  scene_model.cc
  scene_object.cc
  scene_recognizer.cc
  symmetry.cc
  topology_selection/neighbourhood.cc
  topology_selection/optimizer.cc
  topology_selection/test_set.cc
  topology_selection/topology_cost.cc
  topology_selection/topology_evaluator.cc
  topology_selection/topology_selection.cc
  tracks.cc
  voting_space.cc)
target_include_directories(sightline_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(sightline_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE sightline_warnings)
