# Tests of shared/: one GoogleTest binary per *_test.cpp. Labels per test: "concurrency" for the
# multi-thread / multi-process ones (also run under TSan; their fork children only touch atomics
# and shared memory, then _exit), "unit" for the rest.
file(GLOB SHARED_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(SHARED_CONCURRENCY_TESTS event_test spsc_ring_test latest_cell_test frame_pool_test frame_pool_process_test)
foreach(src ${SHARED_TESTS})
  get_filename_component(n ${src} NAME_WE)
  if(n IN_LIST SHARED_CONCURRENCY_TESTS)
    reflex_test(NAME shared_${n} SOURCES ${src} LIBS reflex_shared LABELS "unit;concurrency" TIMEOUT 120)
  else()
    reflex_test(NAME shared_${n} SOURCES ${src} LIBS reflex_shared LABELS "unit" TIMEOUT 60)
  endif()
endforeach()
