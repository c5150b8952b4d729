# Tests mirror the source folders. Labels: "unit"; "concurrency" tests also run under TSan;
# "integration" tests start processes; "hardware" tests skip (GTEST_SKIP) without a device;
# "no-asan" tests are left out of the ASan+UBSan run (each says why).
find_package(GTest REQUIRED)
foreach(sub shared rt linux_side integration faults)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
if(REFLEX_BUILD_BENCH AND NOT REFLEX_SANITIZE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
# Everything labelled "concurrency", so the TSan build compiles only what it runs.
get_property(_conc GLOBAL PROPERTY REFLEX_CONCURRENCY_TESTS)
add_custom_target(concurrency-tests)
if(_conc)
  add_dependencies(concurrency-tests ${_conc})
endif()
# The rule every function follows (under ~80 lines), read on the whole source tree.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND AND NOT REFLEX_SANITIZE)
  add_test(NAME style_function_length COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/style/function_length.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(style_function_length PROPERTIES LABELS unit TIMEOUT 60)
endif()
