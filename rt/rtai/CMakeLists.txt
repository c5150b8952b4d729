# rt/rtai/: the RTAI LXRT-compatible C API (include/rtai_*.h) over a C++ core.
# reflex_rtai: SHARED library for C programs (`cc prog.c -Irt/rtai/include -lreflex_rtai`; only the
# C API is exported, see exports.map). reflex_rtai_static: the same objects as a static library, for
# reflex's own C++ code and tests (one copy of reflex::Clock per binary).
set(REFLEX_RTAI_SOURCES core.cpp reap.cpp tasks.cpp timing.cpp sem.cpp mbx.cpp msg.cpp shm.cpp registry.cpp bits.cpp msgq.cpp kernel_only.cpp)

add_library(reflex_rtai_static STATIC ${REFLEX_RTAI_SOURCES})
target_include_directories(reflex_rtai_static PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(reflex_rtai_static PUBLIC reflex_rt reflex_shared Threads::Threads)
reflex_target(reflex_rtai_static)

add_library(reflex_rtai SHARED ${REFLEX_RTAI_SOURCES})
target_include_directories(reflex_rtai PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/reflex-rtai>)
target_link_libraries(reflex_rtai PRIVATE reflex_rt reflex_shared PUBLIC Threads::Threads)
target_link_options(reflex_rtai PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map"
                                        "LINKER:--no-undefined")
set_target_properties(reflex_rtai PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                             LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
reflex_target(reflex_rtai)

# Installed as libreflex_rtai.so + <prefix>/include/reflex-rtai/rtai_*.h (the pkg-config file that
# points there comes with packaging).
install(TARGETS reflex_rtai LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/reflex-rtai FILES_MATCHING PATTERN "rtai*.h")
