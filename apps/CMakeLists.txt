# The `herd` command line only: option parsing, progress, output writing, exit codes. Every stage of the mission
# lives in a library (mission/, render/); apps/ calls them.
add_executable(herd
  main.cc common.cc mission_cli.cc
  cmd_simulate.cc cmd_formation.cc cmd_summary.cc cmd_map.cc cmd_plan.cc cmd_run.cc cmd_bench_plan.cc
  cmd_batch.cc cmd_summarize.cc cmd_compare.cc cmd_render.cc cmd_view.cc)
target_link_libraries(herd PRIVATE herd::mission herd::render CLI11::CLI11 herd_warnings)
target_compile_definitions(herd PRIVATE HERD_VERSION="${PROJECT_VERSION}")
install(TARGETS herd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
