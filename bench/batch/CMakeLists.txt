# Batch throughput: Table I trials per second with 1 and 2 worker threads (see docs/batch.md).
add_executable(batch_bench batch_bench.cc)
target_link_libraries(batch_bench PRIVATE herd::mission benchmark::benchmark herd_warnings)
target_compile_definitions(batch_bench PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
