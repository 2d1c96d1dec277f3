# libFuzzer entry points for the mission library's readers of outside input (the map readers' are in
# tests/maps/fuzz). Built with -DHERD_BUILD_FUZZ=ON and clang; scripts/fuzz builds and runs them all with their seed
# corpora (tests/fuzz/corpus/NAME); docs/reliability.md.
if(NOT HERD_BUILD_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HERD_BUILD_FUZZ needs clang (CXX=clang++)")
endif()
foreach(name scenario result batch_jsonl)
  add_executable(fuzz_${name} ${name}_fuzz.cc)
  target_link_libraries(fuzz_${name} PRIVATE herd::mission herd::render)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
