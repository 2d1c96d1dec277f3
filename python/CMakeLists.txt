# The Python package `herd` (docs/python.md): the compiled module herd._herd (pybind11 bindings of herd::mission,
# herd::maps, herd::control) and the pure-Python layer, assembled in build/python/herd so that tests import it
# straight from the build tree (PYTHONPATH=build/python).
set(HERD_PY_DIR ${CMAKE_CURRENT_BINARY_DIR})
pybind11_add_module(herd_python MODULE NO_EXTRAS  # no LTO: the static libraries are not LTO objects
  src/module.cc src/convert.cc src/errors.cc src/scenario.cc src/world.cc src/run.cc src/batch.cc src/simulator.cc
  src/env.cc)
set_target_properties(herd_python PROPERTIES OUTPUT_NAME _herd LIBRARY_OUTPUT_DIRECTORY ${HERD_PY_DIR}/herd)
target_link_libraries(herd_python PRIVATE herd::mission herd_warnings)
# The static libraries stay inside the module: their symbols hidden, calls between them bound directly (no PLT).
target_link_options(herd_python PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic)

# The pure-Python files, copied next to the module (re-copied when they change).
set(HERD_PY_FILES __init__.py __init__.pyi py.typed _json.py _pickle.py _table.py dask.py plot.py errors.py env.py)
foreach(f ${HERD_PY_FILES})
  configure_file(herd/${f} ${HERD_PY_DIR}/herd/${f} COPYONLY)
endforeach()

# Installed where the pinned interpreter imports it under the default prefix /usr/local
# (other prefixes: PYTHONPATH=PREFIX/lib/pythonX.Y/dist-packages, README).
set(HERD_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages" CACHE STRING
  "Install folder of the Python package, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS herd_python LIBRARY DESTINATION ${HERD_PYTHON_INSTALL_DIR}/herd COMPONENT python)
list(TRANSFORM HERD_PY_FILES PREPEND herd/)
install(FILES ${HERD_PY_FILES} DESTINATION ${HERD_PYTHON_INSTALL_DIR}/herd COMPONENT python)

if(HERD_BUILD_TESTS)
  # pytest through the pinned interpreter, one CTest test per test file (label python).
  file(GLOB HERD_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t ${HERD_PY_TESTS})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name}
      COMMAND ${HERD_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${HERD_PY_DIR};HERD_BIN=$<TARGET_FILE:herd>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

if(HERD_BUILD_TESTS)
  # cmake --install of the python component into a scratch prefix, imported from there by the pinned interpreter.
  add_test(NAME python.install
    COMMAND bash -c "rm -rf \"$1\" && \"$2\" --install \"$3\" --component python --prefix \"$1\" >/dev/null && cd / && PYTHONPATH=\"$1/${HERD_PYTHON_INSTALL_DIR}\" \"$4\" -c 'import herd, sys; assert herd.__file__.startswith(sys.argv[1]), herd.__file__; assert herd.formation(2, 4, 1.0)[\"speed\"] == 4.0' \"$1\""
      bash ${CMAKE_CURRENT_BINARY_DIR}/install-test ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${HERD_PYTHON_EXECUTABLE})
  set_tests_properties(python.install PROPERTIES LABELS python TIMEOUT 120)
endif()
