# Unit tests of core/ use core alone; the real-data tests read files through
# formats/ and convert/, as the server does.
add_executable(core_tests
  demonstrated_places_test.cc
  learning_bounds_test.cc
  direct_search_test.cc
  next_best_view_test.cc
  parallel_for_test.cc
  relation_merge_test.cc
  relation_topology_test.cc
  ism_tree_builder_test.cc
  pose_prediction_test.cc
  symmetry_test.cc
  point_grid_test.cc
  present_objects_test.cc
  voting_space_test.cc
  scene_recognizer_test.cc
  search_step_test.cc
  topology_search_test.cc
  tracks_test.cc
  topology_selection_test.cc)
target_link_libraries(core_tests PRIVATE sightline_core GTest::gtest GTest::gtest_main sightline_warnings)
target_include_directories(core_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(core_tests)

add_executable(core_real_data_tests real_data_recognition_test.cc real_data_topology_test.cc
  real_data_prediction_test.cc real_data_nbv_test.cc)
target_link_libraries(core_real_data_tests PRIVATE
  sightline_core sightline_convert sightline_formats sightline_build_paths GTest::gtest GTest::gtest_main
  sightline_warnings)
target_include_directories(core_real_data_tests PRIVATE ${PROJECT_SOURCE_DIR})
# A high COST makes ctest start these first: two of them take minutes, and
# started late they would run alone at the end of the suite. The label
# `optimized` selects them for scripts/test's optimized pass: the sanitizer
# pass samples the recordings.
gtest_discover_tests(core_real_data_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 900 COST 1000 LABELS optimized)
