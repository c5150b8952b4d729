# Installation and packaging of reflex (included once from the top-level CMakeLists.txt, after
# every part is defined):
#   - binaries to <prefix>/bin, configs to <sysconfdir>/reflex (pass -DCMAKE_INSTALL_SYSCONFDIR=/etc
#     with -DCMAKE_INSTALL_PREFIX=/usr for a robot), systemd units to <prefix>/lib/systemd/system;
#   - reflex::rtai (libreflex_rtai.so, the RTAI LXRT-compatible C API), reflex::rtdb
#     (libreflex_rtdb.so, the CAMBADA RTDB C API) and reflex::pman (libreflex_pman.so, the CAMBADA
#     PMAN C API) exported for find_package(reflex);
#   - pkg-config files reflex-rtai.pc, reflex-rtdb.pc and reflex-pman.pc, relocatable (${pcfiledir}).
include(CMakePackageConfigHelpers)

# --- the RTDB C API as a shared library: reflex_rtdb's objects, C API exported only ---
# (reflex_rtdb itself stays a static library for reflex's own C++ code.)
add_library(reflex_rtdb_c SHARED ${CMAKE_CURRENT_LIST_DIR}/package/empty.c)
target_link_libraries(reflex_rtdb_c PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,reflex_rtdb>" reflex_shared Threads::Threads)
target_include_directories(reflex_rtdb_c INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/linux_side/rtdb/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/reflex>)
target_link_options(reflex_rtdb_c PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_LIST_DIR}/package/reflex_rtdb_c.map"
                                          "LINKER:--no-undefined")
set_target_properties(reflex_rtdb_c PROPERTIES OUTPUT_NAME reflex_rtdb EXPORT_NAME rtdb LINKER_LANGUAGE CXX
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      LINK_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/package/reflex_rtdb_c.map)
reflex_target(reflex_rtdb_c)
set_target_properties(reflex_rtai PROPERTIES EXPORT_NAME rtai)

# --- the PMAN C API (pman.h) as a shared library, the same way ---
add_library(reflex_pman SHARED ${CMAKE_CURRENT_LIST_DIR}/package/empty.c)
target_link_libraries(reflex_pman PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,reflex_pman_core>" reflex_shared Threads::Threads)
target_include_directories(reflex_pman INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/linux_side/pman/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/reflex>)
target_link_options(reflex_pman PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_LIST_DIR}/package/reflex_pman.map"
                                        "LINKER:--no-undefined")
set_target_properties(reflex_pman PROPERTIES EXPORT_NAME pman LINKER_LANGUAGE CXX
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      LINK_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/package/reflex_pman.map)
reflex_target(reflex_pman)

install(TARGETS reflex_rtai reflex_rtdb_c reflex_pman EXPORT reflexTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT reflexTargets NAMESPACE reflex:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/reflex)

# --- binaries (those whose own CMakeLists do not install them) ---
foreach(tool reflex-vision reflex-executive reflex-exec-stats reflex-latency reflex-report reflex-sim
             reflex-vision-eval)
  if(TARGET ${tool})
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

# --- configuration: <sysconfdir>/reflex (rtdb.conf comes with linux_side/rtdb) ---
set(REFLEX_PKG_CONFDIR ${CMAKE_INSTALL_SYSCONFDIR}/reflex)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${REFLEX_PKG_CONFDIR}
        PATTERN systemd EXCLUDE PATTERN debian-packages.txt EXCLUDE PATTERN "*.md" EXCLUDE)
# robot.yaml names its files as config/<file>: the units run in <datadir>/reflex, where `config`
# links to the installed configuration.
install(CODE "
  set(_conf \"${REFLEX_PKG_CONFDIR}\")
  if(NOT IS_ABSOLUTE \"\${_conf}\")
    set(_conf \"\${CMAKE_INSTALL_PREFIX}/\${_conf}\")
  endif()
  set(_dir \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/reflex\")
  file(MAKE_DIRECTORY \"\${_dir}\")
  file(REMOVE \"\${_dir}/config\")
  file(CREATE_LINK \"\${_conf}\" \"\${_dir}/config\" SYMBOLIC)
  message(STATUS \"Linking: \${_dir}/config -> \${_conf}\")
")

# --- systemd units: paths follow the install dirs ---
foreach(unit reflex-vision.service reflex-bridge.service)
  file(READ ${PROJECT_SOURCE_DIR}/config/systemd/${unit} _u)
  string(REPLACE "/usr/bin/" "${CMAKE_INSTALL_FULL_BINDIR}/" _u "${_u}")
  string(REPLACE "/etc/reflex/" "${CMAKE_INSTALL_FULL_SYSCONFDIR}/reflex/" _u "${_u}")
  string(REPLACE "/usr/share/reflex" "${CMAKE_INSTALL_FULL_DATADIR}/reflex" _u "${_u}")
  file(WRITE ${CMAKE_BINARY_DIR}/systemd/${unit} "${_u}")
  install(FILES ${CMAKE_BINARY_DIR}/systemd/${unit} DESTINATION lib/systemd/system)
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/config/systemd/reflex-vision.service
             ${PROJECT_SOURCE_DIR}/config/systemd/reflex-bridge.service)
install(FILES ${PROJECT_SOURCE_DIR}/config/DEPLOYING.md DESTINATION ${CMAKE_INSTALL_DOCDIR} OPTIONAL)

# --- pkg-config, relocatable: paths relative to the .pc file's own folder ---
set(_pcdir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH _up /x/${_pcdir} /x)
string(REGEX REPLACE "/$" "" _up "${_up}")
set(REFLEX_PC_PREFIX "\${pcfiledir}/${_up}")
foreach(v LIBDIR INCLUDEDIR SYSCONFDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${v}}")
    set(REFLEX_PC_${v} "${CMAKE_INSTALL_${v}}")
  else()
    set(REFLEX_PC_${v} "\${prefix}/${CMAKE_INSTALL_${v}}")
  endif()
endforeach()
foreach(pc reflex-rtai reflex-rtdb reflex-pman)
  configure_file(${CMAKE_CURRENT_LIST_DIR}/package/${pc}.pc.in ${CMAKE_BINARY_DIR}/pkgconfig/${pc}.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/pkgconfig/${pc}.pc DESTINATION ${_pcdir})
endforeach()

# --- find_package(reflex) ---
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/package/reflexConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/reflexConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/reflex
  PATH_VARS REFLEX_PKG_CONFDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/reflexConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/reflexConfig.cmake ${CMAKE_BINARY_DIR}/cmake/reflexConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/reflex)
