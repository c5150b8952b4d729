# linux_side/rtcheck: reflex-rtcheck, the preflight of a robot (checks in reflex_rtcheck, so tests
# run them on crafted /proc and /sys trees).
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
add_library(reflex_rtcheck STATIC rtcheck.cpp)
target_include_directories(reflex_rtcheck PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(reflex_rtcheck PUBLIC reflex_shared PRIVATE reflex_hw reflex_pipeline_core nlohmann_json::nlohmann_json)
reflex_target(reflex_rtcheck)

add_executable(reflex-rtcheck main.cpp)
target_link_libraries(reflex-rtcheck PRIVATE reflex_rtcheck CLI11::CLI11)
reflex_target(reflex-rtcheck)
install(TARGETS reflex-rtcheck RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
