# Load times and query rates of herd::maps on the real maps in data/maps (docs/maps.md has the figures).
add_executable(maps_bench maps_bench.cc)
target_link_libraries(maps_bench PRIVATE herd::maps benchmark::benchmark herd_warnings)
target_compile_definitions(maps_bench PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
