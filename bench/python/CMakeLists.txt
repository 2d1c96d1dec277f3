# The C++ side of the Python overhead benchmark (bench/python/bench_python.py, docs/python.md).
add_executable(run_mission_timer run_mission_timer.cc)
target_link_libraries(run_mission_timer PRIVATE herd::mission herd_warnings)
