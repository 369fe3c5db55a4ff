# Included from the top-level CMakeLists.txt when tests or benchmarks are built.
# The only compile that names the checkout (see build_paths.h). It names the
# programs without depending on them: a test that runs one adds that
# dependency itself.
add_library(sightline_build_paths STATIC ${CMAKE_CURRENT_LIST_DIR}/build_paths.cc)
target_include_directories(sightline_build_paths PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_build_paths PRIVATE sightline_warnings)
target_compile_definitions(sightline_build_paths PRIVATE
  SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SIGHTLINE_SIGHTLINED="$<TARGET_FILE:sightlined>"
  SIGHTLINE_CLI="$<TARGET_FILE:sightline>"
  SIGHTLINE_SIM="$<TARGET_FILE:sightline-sim>"
  SIGHTLINE_MAKE_EXAMPLES="$<TARGET_FILE:sightline-make-examples>")
