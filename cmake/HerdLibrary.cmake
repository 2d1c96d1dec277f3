# herd_add_library(NAME SOURCES src... [PUBLIC dep...] [PRIVATE dep...])
# One herd library: target herd_NAME (alias herd::NAME, exported as herd::NAME), static, C++17. Its public headers
# live in NAME/include/herd/NAME/ and are installed from there; its private headers sit beside its sources and are
# included by their path from the repository root (the top-level include directory, never installed).
function(herd_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(herd_${name} STATIC ${ARG_SOURCES})
  add_library(herd::${name} ALIAS herd_${name})
  set_target_properties(herd_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME herd_${name})
  target_compile_features(herd_${name} PUBLIC cxx_std_17)
  target_include_directories(herd_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(herd_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE} $<BUILD_INTERFACE:herd_warnings>)
  install(TARGETS herd_${name} EXPORT herdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
