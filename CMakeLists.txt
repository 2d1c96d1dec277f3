cmake_minimum_required(VERSION 3.18)
project(herd VERSION 0.2.0 DESCRIPTION "Robotic herding with planned routes" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HERD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HERD_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(HERD_BUILD_HEAVY_TESTS "Build the tests labelled heavy (the sanitized suites skip them)" ON)
option(HERD_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# Sanitized builds (scripts/test --sanitize): every target of the build, tests included, gets the flags; the
# installed package does not carry them (tests/cmake_export passes them to its consumer by hand).
set(HERD_SANITIZE "" CACHE STRING "Sanitizers for the whole build: address;undefined, or thread (docs/reliability.md)")
if(HERD_SANITIZE)
  list(JOIN HERD_SANITIZE "," HERD_SANITIZE_LIST)
  set(HERD_SANITIZE_FLAGS -fsanitize=${HERD_SANITIZE_LIST} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${HERD_SANITIZE_FLAGS})
  add_link_options(-fsanitize=${HERD_SANITIZE_LIST})
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fcl REQUIRED)
find_package(octomap REQUIRED)
find_package(ompl REQUIRED)  # no CMake target in 1.5.2: OMPL_INCLUDE_DIRS / OMPL_LIBRARIES
find_package(Threads REQUIRED)
find_package(nanoflann REQUIRED)  # k-d tree for the Stroembom neighbour search (header-only, libnanoflann-dev)

# Includes resolve in the source tree (README "Layout"): a library's public headers live in <lib>/include/herd/<lib>/
# and are included as "herd/<lib>/x.h" (the same path once installed); private headers sit beside the sources and are
# included by their path from the repository root ("maps/distance_field.h"), which only the build tree sees.
include_directories(${PROJECT_SOURCE_DIR})
include(cmake/HerdLibrary.cmake)

# Warnings travel through an INTERFACE target (not exported).
add_library(herd_warnings INTERFACE)
target_compile_options(herd_warnings INTERFACE -Wall -Wextra -Wpedantic)

# One direction of dependency: apps -> render -> mission -> planning -> maps; mission -> control; all -> core.
foreach(dir core control maps planning mission render apps)
  add_subdirectory(${dir})
endforeach()

if(HERD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python package (python/, docs/python.md): built when pybind11 is found (AUTO), never in sanitized or fuzz
# builds (python cannot load a sanitized module). Pinned to Debian's interpreter, whose numpy and pybind11 it uses.
set(HERD_BUILD_PYTHON AUTO CACHE STRING "Build the Python package: AUTO (when pybind11 is found), ON or OFF")
set(HERD_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the package is built for and tested with")
if(HERD_BUILD_PYTHON AND NOT HERD_SANITIZE AND NOT HERD_BUILD_FUZZ)
  set(Python_EXECUTABLE ${HERD_PYTHON_EXECUTABLE})
  set(PYTHON_EXECUTABLE ${HERD_PYTHON_EXECUTABLE})
  set(PYBIND11_FINDPYTHON ON)
  if(HERD_BUILD_PYTHON STREQUAL "AUTO")
    find_package(pybind11 2.6 CONFIG QUIET)
    execute_process(COMMAND ${HERD_PYTHON_EXECUTABLE} -c "import numpy" RESULT_VARIABLE herd_no_numpy OUTPUT_QUIET ERROR_QUIET)
    if(herd_no_numpy)
      set(pybind11_FOUND FALSE)  # the package's arrays and tests need numpy in that interpreter
    endif()
  else()
    find_package(pybind11 2.6 CONFIG REQUIRED)
  endif()
  if(pybind11_FOUND)
    message(STATUS "herd: Python package for ${HERD_PYTHON_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
    add_subdirectory(python)
  else()
    message(STATUS "herd: no Python package (pybind11, or numpy for ${HERD_PYTHON_EXECUTABLE}, not found)")
  endif()
endif()

if(HERD_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Installed package: find_package(herd) gives herd::core, herd::control, herd::maps, herd::planning, herd::mission, herd::render.
include(CMakePackageConfigHelpers)
install(EXPORT herdTargets NAMESPACE herd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/herd)
configure_package_config_file(cmake/herdConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/herdConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/herd)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/herdConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/herdConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/herdConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/herd)
