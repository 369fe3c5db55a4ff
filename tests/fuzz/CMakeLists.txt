# Fuzz targets (docs/fuzzing.md), one source file each, seeds in
# corpus/<target>/. Every build links each target with corpus_main.cc as
# <target>_corpus, run over its seeds as the ctest Fuzz.<target>.Corpus.
# With SIGHTLINE_FUZZ=ON (clang) each is also a libFuzzer binary <target>
# (built by the target fuzz_all, run by run_fuzzers.sh), linked with copies
# of the libraries it fuzzes that carry coverage instrumentation: the rest
# of the same build (server, clients, tests) stays uninstrumented.
if(SIGHTLINE_FUZZ)
  add_custom_target(fuzz_all)
  # Asserts on (-UNDEBUG) wherever the fuzzer reaches.
  set(fuzz_compile_options -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined -UNDEBUG)
endif()

# sightline_fuzz_library(<library>): <library>_fuzz, built from the same
# sources with the same include directories, definitions and links, plus
# coverage instrumentation.
function(sightline_fuzz_library library)
  if(TARGET ${library}_fuzz)
    return()
  endif()
  get_target_property(sources ${library} SOURCES)
  get_target_property(source_dir ${library} SOURCE_DIR)
  set(absolute_sources)
  foreach(source ${sources})
    cmake_path(ABSOLUTE_PATH source BASE_DIRECTORY ${source_dir})
    list(APPEND absolute_sources ${source})
  endforeach()
  add_library(${library}_fuzz STATIC ${absolute_sources})
  foreach(property INCLUDE_DIRECTORIES COMPILE_DEFINITIONS COMPILE_OPTIONS LINK_LIBRARIES
                   INTERFACE_INCLUDE_DIRECTORIES INTERFACE_COMPILE_DEFINITIONS
                   INTERFACE_LINK_LIBRARIES)
    get_target_property(value ${library} ${property})
    if(value)
      set_property(TARGET ${library}_fuzz PROPERTY ${property} "${value}")
    endif()
  endforeach()
  target_compile_options(${library}_fuzz PRIVATE ${fuzz_compile_options})
endfunction()

# sightline_fuzz_target(<name> <libraries>...): tests/fuzz/<name>.cc.
function(sightline_fuzz_target name)
  add_executable(${name}_corpus ${name}.cc corpus_main.cc)
  target_link_libraries(${name}_corpus PRIVATE ${ARGN} sightline_warnings)
  add_test(NAME Fuzz.${name}.Corpus COMMAND ${name}_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(SIGHTLINE_FUZZ)
    set(instrumented)
    foreach(library ${ARGN})
      sightline_fuzz_library(${library})
      list(APPEND instrumented ${library}_fuzz)
    endforeach()
    add_executable(${name} ${name}.cc)
    target_compile_options(${name} PRIVATE ${fuzz_compile_options} -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE ${instrumented} sightline_warnings)
    add_dependencies(fuzz_all ${name})
  endif()
endfunction()

sightline_fuzz_target(fuzz_demonstration_json sightline_formats)
sightline_fuzz_target(fuzz_asr_recording sightline_formats)
sightline_fuzz_target(fuzz_request_validation sightline_requests sightline_convert sightline_auth)
sightline_fuzz_target(fuzz_http_transcoder sightline_requests)
sightline_fuzz_target(fuzz_http_gateway sightline_http_gateway)
sightline_fuzz_target(fuzz_http_head sightline_http_gateway)
