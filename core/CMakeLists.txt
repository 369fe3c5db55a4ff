# The algorithms: pure C++20 + Eigen. No I/O, no gRPC, no protobuf; threads only
# to evaluate topologies and rate views in parallel.
add_library(sightline_core
  heuristic_trainer.cc
  interruption.cc
  ism_tree_builder.cc
  learner.cc
  learning_bounds.cc
  next_best_view/camera_model.cc
  next_best_view/hex_grid.cc
  next_best_view/next_best_view.cc
  next_best_view/occupancy_map.cc
  next_best_view/prediction_cloud.cc
  next_best_view/robot_model.cc
  next_best_view/sphere_samples.cc
  next_best_view/view_rater.cc
  parallel_for.cc
  pose_prediction/pose_predictor.cc
  point_grid.cc
  present_objects.cc
  relation_topology.cc
  relation_merge.cc
  scene_model.cc
  scene_object.cc
  scene_recognizer.cc
  search/demonstrated_places.cc
  search/direct_search.cc
  search/detection_fusion.cc
  search/search_step.cc
  symmetry.cc
  tolerance.cc
  topology_selection/neighbourhood.cc
  topology_selection/constructive_start.cc
  topology_selection/optimizer.cc
  topology_selection/pair_recognizers.cc
  topology_selection/relation_rejections.cc
  topology_selection/test_set.cc
  topology_selection/topology_cost.cc
  topology_selection/topology_evaluator.cc
  topology_selection/topology_selection.cc
  tracks.cc
  voting_space.cc)
target_include_directories(sightline_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(sightline_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE sightline_warnings)
