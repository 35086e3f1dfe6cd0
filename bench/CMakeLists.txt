# Benchmark programs (bench_*.c): built with the project, never run as tests.
# Each prints its figures (median of several runs).
file(GLOB KO_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c")
foreach(src IN LISTS KO_BENCH_SOURCES)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE kartopt_lib)
endforeach()
