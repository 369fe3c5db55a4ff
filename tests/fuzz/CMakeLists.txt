# Fuzz targets (docs/fuzzing.md), one source file each, seeds in
# corpus/<target>/. With SIGHTLINE_FUZZ=ON (clang) each is a libFuzzer binary,
# built by the target fuzz_all and run by run_fuzzers.sh; otherwise each gets
# corpus_main.cc and runs over its seeds as the ctest Fuzz.<target>.Corpus.
if(SIGHTLINE_FUZZ)
  add_custom_target(fuzz_all)
endif()

# sightline_fuzz_target(<name> <libraries>...): tests/fuzz/<name>.cc.
function(sightline_fuzz_target name)
  if(SIGHTLINE_FUZZ)
    add_executable(${name} ${name}.cc)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all ${name})
  else()
    add_executable(${name} ${name}.cc corpus_main.cc)
    add_test(NAME Fuzz.${name}.Corpus COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  target_link_libraries(${name} PRIVATE ${ARGN} sightline_warnings)
endfunction()

sightline_fuzz_target(fuzz_demonstration_json sightline_formats)
sightline_fuzz_target(fuzz_asr_recording sightline_formats)
sightline_fuzz_target(fuzz_request_validation sightline_requests sightline_convert sightline_auth)
sightline_fuzz_target(fuzz_http_transcoder sightline_requests)
