# linux_side/: everything that runs as ordinary Linux processes. One sub-library per concern.
foreach(sub rtdb vision capture hw team pipeline tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
