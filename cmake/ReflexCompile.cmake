# Warnings and sanitizers for every reflex target: call reflex_target(<name>).
set(REFLEX_WARNINGS -Wall -Wextra -Wconversion -Wshadow -Wno-missing-field-initializers)
if(REFLEX_WERROR)
  list(APPEND REFLEX_WARNINGS -Werror)
endif()

if(REFLEX_SANITIZE)
  if(REFLEX_SANITIZE STREQUAL "address,undefined")
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
  elseif(REFLEX_SANITIZE STREQUAL "thread")
    add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
    add_link_options(-fsanitize=thread)
  else()
    message(FATAL_ERROR "REFLEX_SANITIZE must be empty, 'address,undefined' or 'thread' (got '${REFLEX_SANITIZE}')")
  endif()
endif()

function(reflex_target name)
  target_compile_options(${name} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${REFLEX_WARNINGS}>
                                         $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -Wconversion -Wshadow>)
  if(REFLEX_WERROR)
    target_compile_options(${name} PRIVATE -Werror)
  endif()
endfunction()

# reflex_test(NAME <n> SOURCES <...> LIBS <...> [LABELS <...>] [TIMEOUT s])
# A GoogleTest binary registered with CTest; every test has a timeout (default 120 s).
# Tests that need helper executables or data can add them with add_dependencies / ENVIRONMENT.
function(reflex_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  reflex_target(${T_NAME})
  # Tests that replace operator new/delete with malloc/free (to count allocations) trip g++ 12's
  # -Wmismatched-new-delete once inlining (as under ASan) pairs gtest's `new` with our free().
  target_compile_options(${T_NAME} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wno-mismatched-new-delete>)
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
  if("concurrency" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY REFLEX_CONCURRENCY_TESTS ${T_NAME})
  endif()
endfunction()
