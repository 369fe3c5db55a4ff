# Each area keeps its tests in its own folder. Real-data tests find
# ../shared/data (or $SIGHTLINE_DATA_DIR); without it they skip, except under
# CI=true where missing real data fails them.
include(GoogleTest)
file(GLOB test_areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${test_areas})
  if(IS_DIRECTORY ${area} AND EXISTS ${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# The deployment files in deploy/ parse and agree with each other and with
# sightlined's flags (needs python3-yaml; runs systemd-analyze when present).
add_test(NAME Deploy.ManifestsAndUnitAreValid
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy/validate_deploy.py ${PROJECT_SOURCE_DIR})
