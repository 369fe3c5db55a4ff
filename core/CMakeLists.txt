# The algorithms: pure C++20 + Eigen. No I/O, no gRPC, no protobuf, no threads.
add_library(sightline_core
  ism_tree_builder.cc
  learner.cc
  relation_topology.cc
  scene_model.cc
  scene_object.cc
  scene_recognizer.cc
  symmetry.cc
  tracks.cc
  voting_space.cc)
target_include_directories(sightline_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_core PUBLIC Eigen3::Eigen PRIVATE sightline_warnings)
