# shared/: what both sides map (shm layouts, ring, cell, frame pool, clock, statistics).
# Depends on nothing else of ours. Target: reflex_shared. Include as "shared/<file>.hpp".
file(GLOB REFLEX_SHARED_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(reflex_shared STATIC ${REFLEX_SHARED_SOURCES})
target_include_directories(reflex_shared PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_definitions(reflex_shared PUBLIC
  REFLEX_MAX_AGENTS=${REFLEX_MAX_AGENTS} REFLEX_MAX_ITEMS=${REFLEX_MAX_ITEMS} REFLEX_MAX_READERS=${REFLEX_MAX_READERS})
target_link_libraries(reflex_shared PUBLIC Threads::Threads rt)
reflex_target(reflex_shared)
