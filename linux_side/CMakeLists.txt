# linux_side/: everything that runs as ordinary Linux processes. One sub-library per concern,
# each sub-folder with its own CMakeLists.txt (targets may refer to each other in any order).
file(GLOB REFLEX_LINUX_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(part ${REFLEX_LINUX_PARTS})
  get_filename_component(dir ${part} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
