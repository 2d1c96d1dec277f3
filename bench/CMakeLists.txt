find_package(benchmark REQUIRED)
foreach(dir control maps planning mission batch baseline python)
  add_subdirectory(${dir})
endforeach()
