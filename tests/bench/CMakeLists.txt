# Benchmarks: one folder per part, each with its own CMakeLists.txt (bench_<something> targets).
file(GLOB REFLEX_BENCH_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(part ${REFLEX_BENCH_PARTS})
  get_filename_component(dir ${part} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
