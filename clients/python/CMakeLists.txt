# The Python client (docs/python.md): the package with its protobuf and gRPC
# modules generated into the build tree by generate_stubs.py (the script the
# package build runs too), and its pytest run against this build's
# sightlined and sightline. Added from the root, in test builds, after
# enable_testing().
set(SIGHTLINE_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Debian's python3, the one that sees python3-grpcio, python3-protobuf and python3-pytest")
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)

set(py_lib ${CMAKE_CURRENT_BINARY_DIR}/lib)
file(GLOB py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sightline/*.py)
file(GLOB py_protos CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/proto/sightline/v1/*.proto)
set(py_stamp ${CMAKE_CURRENT_BINARY_DIR}/python_client.stamp)
add_custom_command(
  OUTPUT ${py_stamp}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${py_lib}/sightline
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/sightline ${py_lib}/sightline
  COMMAND ${SIGHTLINE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py --out ${py_lib}
    --proto-dir ${PROJECT_SOURCE_DIR}/proto --protoc $<TARGET_FILE:protobuf::protoc>
    --plugin ${GRPC_PYTHON_PLUGIN}
  COMMAND ${CMAKE_COMMAND} -E touch ${py_stamp}
  DEPENDS ${py_sources} ${py_protos} ${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py
  COMMENT "Python client: package and generated stubs in ${py_lib}")
add_custom_target(python_client ALL DEPENDS ${py_stamp})

# One test: the tests start servers of their own, one at a time.
add_test(NAME Python.Client
         COMMAND ${SIGHTLINE_PYTHON} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(Python.Client PROPERTIES
  LABELS python RUN_SERIAL TRUE TIMEOUT 900
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${py_lib};SIGHTLINED=$<TARGET_FILE:sightlined>;SIGHTLINE_CLI=$<TARGET_FILE:sightline>;SIGHTLINE_EXAMPLES=${PROJECT_SOURCE_DIR}/examples")
