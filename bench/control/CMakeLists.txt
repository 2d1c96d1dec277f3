add_executable(bench_control control_bench.cc)
target_link_libraries(bench_control PRIVATE herd::control benchmark::benchmark herd_warnings)
