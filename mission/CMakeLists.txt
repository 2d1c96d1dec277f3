# herd::mission: the product's main job as a library: scenarios, run_mission (plan, start check, approach, the
# monitored closed loop), typed results and their JSON, batches with result sinks, statistics.
herd_add_library(mission
  SOURCES batch.cc compare.cc io.cc result.cc results_file.cc run.cc scenario.cc statistics.cc result_read.cc records.cc
          internal/closed_loop.cc internal/moving_monitor.cc
  PUBLIC herd::control herd::maps herd::planning nlohmann_json::nlohmann_json Threads::Threads)
