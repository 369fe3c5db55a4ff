# The generator of the example demonstrations, queries and world in this
# folder (README.md); tests/clients checks that it reproduces them byte for byte.
add_executable(sightline-make-examples generator/make_examples.cc generator/make_example_world.cc)
target_link_libraries(sightline-make-examples
  PRIVATE Eigen3::Eigen sightline_formats sightline_proto CLI11::CLI11 nlohmann_json::nlohmann_json
          sightline_warnings)
