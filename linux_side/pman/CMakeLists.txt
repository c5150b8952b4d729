# linux_side/pman: CAMBADA's process manager (pman.h) over reflex — the C API on a process table in
# shared memory, with reflex's one release rule, precedences and timing changes (rt/dispatch); the
# pman.conf reader; the reflex-pman tool. Targets: reflex_pman_core (static, for reflex's own code
# and tests), reflex_pman (libreflex_pman.so: the C API only, what CAMBADA programs link; added by
# cmake/ReflexPackage.cmake), reflex-pman.
add_library(reflex_pman_core STATIC pman.cpp pman_print.cpp pman_conf.cpp host.cpp)
target_include_directories(reflex_pman_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)  # CAMBADA code says #include "pman.h"
target_link_libraries(reflex_pman_core PUBLIC reflex_shared reflex_dispatch Threads::Threads)
reflex_target(reflex_pman_core)

find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(reflex-pman pman_tool.cpp)
target_link_libraries(reflex-pman PRIVATE reflex_pman_core nlohmann_json::nlohmann_json CLI11::CLI11)
reflex_target(reflex-pman)

install(TARGETS reflex-pman RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES include/pman.h include/pmandefs.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/reflex)
