# API messages <-> core values: the only place that knows both.
add_library(sightline_convert proto_conversion.cc request_conversion.cc search_conversion.cc
            occupancy_map_conversion.cc)
target_include_directories(sightline_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_convert PUBLIC sightline_core sightline_proto PRIVATE sightline_warnings)
