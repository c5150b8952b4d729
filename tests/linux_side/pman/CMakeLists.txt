# Tests of linux_side/pman and of the rt/dispatch pieces it is built from (prefix pman_).
reflex_test(NAME pman_dispatch_pieces_test SOURCES dispatch_pieces_test.cpp LIBS reflex_dispatch LABELS unit TIMEOUT 30)
reflex_test(NAME pman_conf_test SOURCES pman_conf_test.cpp LIBS reflex_pman_core LABELS unit TIMEOUT 30)

# A slave in C, as CAMBADA's pman-slave-tester (pman.h must be plain C).
add_executable(pman_test_slave pman_test_slave.c)
target_link_libraries(pman_test_slave PRIVATE reflex_pman_core)
set_target_properties(pman_test_slave PROPERTIES LINKER_LANGUAGE CXX)
reflex_target(pman_test_slave)

reflex_test(NAME pman_api_test SOURCES pman_api_test.cpp LIBS reflex_pman_core LABELS integration TIMEOUT 120)
target_compile_definitions(pman_api_test PRIVATE REFLEX_PMAN_SLAVE="$<TARGET_FILE:pman_test_slave>")
add_dependencies(pman_api_test pman_test_slave)

# A master and slaves written against CAMBADA's pman.h, built with pkg-config against an installed
# reflex (installs the whole build tree: depends on every installed target, built by `all`).
reflex_test(NAME pman_installed_test SOURCES pman_installed_test.cpp LABELS integration no-asan TIMEOUT 300)
target_compile_definitions(pman_installed_test PRIVATE REFLEX_BUILD_DIR="${CMAKE_BINARY_DIR}"
                           REFLEX_INSTALLED_SRC="${CMAKE_CURRENT_SOURCE_DIR}/installed")
target_include_directories(pman_installed_test PRIVATE ${PROJECT_SOURCE_DIR})

# no-asan: the whole-heap hook replaces malloc, which ASan must own.
reflex_test(NAME pman_noalloc_test SOURCES pman_noalloc_test.cpp LIBS reflex_pman_core LABELS integration no-asan TIMEOUT 60)
target_compile_definitions(pman_noalloc_test PRIVATE REFLEX_PMAN_SLAVE="$<TARGET_FILE:pman_test_slave>")
add_dependencies(pman_noalloc_test pman_test_slave)
