# Tests mirror the source folders. Labels: "concurrency" tests also run under TSan,
# "integration" tests start processes, "hardware" tests skip (CTest skip code 77) without a device.
find_package(GTest REQUIRED)
foreach(sub shared rt linux_side integration)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
if(REFLEX_BUILD_BENCH AND NOT REFLEX_SANITIZE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
