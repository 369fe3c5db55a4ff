# Generated C++ for the public API. Generated code is compiled without our
# warning flags: it is not ours to fix.
set(SIGHTLINE_PROTOS
  sightline/v1/types.proto
  sightline/v1/demonstration.proto
  sightline/v1/model.proto
  sightline/v1/recognition.proto
  sightline/v1/search.proto
  sightline/v1/admin.proto
  sightline/v1/store_export.proto)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen_dir})
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(gen_sources)
foreach(proto ${SIGHTLINE_PROTOS})
  string(REGEX REPLACE "\\.proto$" "" base ${proto})
  set(outs ${gen_dir}/${base}.pb.cc ${gen_dir}/${base}.pb.h
           ${gen_dir}/${base}.grpc.pb.cc ${gen_dir}/${base}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${gen_dir}
      --grpc_out=${gen_dir}
      --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
      ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    COMMENT "protoc ${proto}")
  list(APPEND gen_sources ${outs})
endforeach()

add_library(sightline_proto ${gen_sources})
target_include_directories(sightline_proto SYSTEM PUBLIC ${gen_dir})
target_link_libraries(sightline_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
