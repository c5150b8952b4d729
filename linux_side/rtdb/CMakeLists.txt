# linux_side/rtdb: the local real-time database (CAMBADA-compatible C API + typed C++ API), the
# rtdb.conf parser, the datatype registry and the reflex-rtdb tool. Target: reflex_rtdb.
add_library(reflex_rtdb STATIC
  rtdb_conf.cpp
  rtdb_table.cpp
  rtdb_paths.cpp
  type_registry.cpp
  usage_lock.cpp
  rtdb.cpp
  rtdb_c.cpp)
# rtdbdefs.h carries this build's limits (MAX_AGENTS, MAX_RECS), so it is generated.
configure_file(include/rtdbdefs.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/rtdbdefs.h @ONLY)
target_include_directories(reflex_rtdb PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>   # CAMBADA code says #include "rtdb.h"
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
# Where an installed program finds the installed rtdb.conf: <prefix>/<sysconfdir>/reflex, the prefix
# found from the library's own location (relocatable), and the configured absolute path.
target_compile_definitions(reflex_rtdb PRIVATE
  REFLEX_RTDB_INSTALLED_CONF="${CMAKE_INSTALL_FULL_SYSCONFDIR}/reflex/rtdb.conf"
  REFLEX_RTDB_SYSCONFDIR="${CMAKE_INSTALL_SYSCONFDIR}"
  REFLEX_RTDB_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(reflex_rtdb PUBLIC reflex_shared)
reflex_target(reflex_rtdb)

find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(reflex-rtdb rtdb_tool.cpp rtdb_probe.cpp)
# GCC 12 misreports -Wmaybe-uninitialized inside <regex>'s own std::function moves at -O1 (the
# sanitizer builds; GCC PR 105562, fixed in GCC 13): not this file's code, so not an error here.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_source_files_properties(rtdb_probe.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
target_link_libraries(reflex-rtdb PRIVATE reflex_rtdb nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(reflex-rtdb PRIVATE
  REFLEX_RTDB_ITEMS_INCLUDE="${CMAKE_CURRENT_SOURCE_DIR}/include"
  REFLEX_RTDB_INCLUDEDIR="${CMAKE_INSTALL_INCLUDEDIR}")
reflex_target(reflex-rtdb)

install(TARGETS reflex-rtdb RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/config/rtdb.conf DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/reflex)
install(FILES include/rtdb.h include/rtdb_api.h include/rtdb_comm.h include/rtdb_sim.h include/reflex_items.h
              ${CMAKE_CURRENT_BINARY_DIR}/include/rtdbdefs.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/reflex)
