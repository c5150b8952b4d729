# rt/: the hard real-time side (RTAI-style API in user space, executive, hard task modules).
# Core target: reflex_rt (C++). Further targets (the RTAI C API library, the executive, tools)
# are added below by their own CMake files.
add_library(reflex_rt STATIC sched.cpp periodic.cpp)
target_link_libraries(reflex_rt PUBLIC reflex_shared)
reflex_target(reflex_rt)
file(GLOB REFLEX_RT_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(part ${REFLEX_RT_PARTS})
  get_filename_component(dir ${part} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
