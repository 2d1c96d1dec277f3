# With every vehicle and realism option at its default, `herd run --no-timing` of each shipped scenario (the large
# herds left out: slow) prints exactly what it printed when the certified route following landed (issue 21): the
# SHA-256 of each result is in data/results-defaults.sha256. Run from
# the source folder so that scenario_file matches. A change meant to alter these results regenerates the file:
#   names=$(cut -c67- tests/apps/data/results-defaults.sha256)   # in SRC
#   for f in $names; do build/apps/herd run --no-timing data/scenarios/$f > /tmp/$f; done
#   (cd /tmp && sha256sum $names) > tests/apps/data/results-defaults.sha256
# -DHERD=<herd binary> -DSRC=<source folder> -DOUT=<scratch folder>
file(STRINGS ${CMAKE_CURRENT_LIST_DIR}/data/results-defaults.sha256 lines)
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
  message(FATAL_ERROR "results with the options off differ from data/results-defaults.sha256: ${failed} (outputs in ${OUT})")
endif()
