# Load times and query rates of herd::maps on the real maps in data/maps (docs/maps.md has the figures).
add_executable(maps_bench maps_bench.cc)
target_link_libraries(maps_bench PRIVATE herd::maps benchmark::benchmark herd_warnings)
target_compile_definitions(maps_bench PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# Load time and peak memory against map size (PGM vs PNG; OctoMaps of 10^6 .. 10^8 voxels): a plain program, each
# case in a child process (docs/maps.md has the table).
add_executable(map_load_bench map_load_bench.cc)
target_link_libraries(map_load_bench PRIVATE herd::maps herd_warnings)
target_compile_definitions(map_load_bench PRIVATE HERD_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
