# With every vehicle and realism option at its default, `herd run --no-timing` of each shipped scenario (the large
# herds left out: slow) prints exactly what main printed before herder vehicles existed (commit 7a4fdf5): the SHA-256
# of each result is in data/results-main-7a4fdf5.sha256. Run from the source folder so that scenario_file matches.
# -DHERD=<herd binary> -DSRC=<source folder> -DOUT=<scratch folder>
file(STRINGS ${CMAKE_CURRENT_LIST_DIR}/data/results-main-7a4fdf5.sha256 lines)
file(MAKE_DIRECTORY ${OUT})
set(failed "")
foreach(line IN LISTS lines)
  string(REGEX MATCH "^([0-9a-f]+)  (.+)$" _ "${line}")
  set(want ${CMAKE_MATCH_1})
  set(name ${CMAKE_MATCH_2})
  execute_process(COMMAND ${HERD} run --no-timing data/scenarios/${name} WORKING_DIRECTORY ${SRC}
                  OUTPUT_FILE ${OUT}/${name} ERROR_QUIET)
  file(SHA256 ${OUT}/${name} got)
  if(NOT got STREQUAL want)
    list(APPEND failed ${name})
  endif()
endforeach()
if(failed)
  message(FATAL_ERROR "results differ from main's (7a4fdf5): ${failed} (outputs in ${OUT})")
endif()
