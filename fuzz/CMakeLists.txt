# libFuzzer targets for the parsers (issue 6). Configure a separate build with clang:
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DKEYLIGHT_FUZZ=ON
#   cmake --build build-fuzz --target fuzz_nrrd fuzz_metaimage fuzz_tf_json
#   scripts/fuzz build-fuzz 600        (seconds per target)
foreach(target nrrd metaimage tf_json)
  add_executable(fuzz_${target} fuzz_parsers.cpp)
  target_link_libraries(fuzz_${target} PRIVATE keylight_common)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_nrrd PRIVATE KEYLIGHT_FUZZ_EXTENSION=".nrrd")
target_compile_definitions(fuzz_metaimage PRIVATE KEYLIGHT_FUZZ_EXTENSION=".mha")
target_compile_definitions(fuzz_tf_json PRIVATE KEYLIGHT_FUZZ_EXTENSION=".json")
