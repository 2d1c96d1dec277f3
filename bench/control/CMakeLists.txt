add_executable(bench_control control_bench.cc)
target_link_libraries(bench_control PRIVATE herd::control benchmark::benchmark herd_warnings)
add_executable(bench_large_herd large_herd_bench.cc)
target_link_libraries(bench_large_herd PRIVATE herd::control benchmark::benchmark herd_warnings)
