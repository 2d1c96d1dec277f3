# The hand-wired OMPL + FCL planner of issue 12 (no herd library): the baseline herd plan is measured against
# (bench/baseline/compare.sh, docs/planning.md).
add_executable(hand_wired_planner hand_wired_planner.cc)
target_include_directories(hand_wired_planner SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(hand_wired_planner PRIVATE fcl ${OCTOMAP_LIBRARIES} ${OMPL_LIBRARIES} yaml-cpp
  Threads::Threads)
