# linux_side/sim/: the synthetic field world (deterministic, seeded), its two cameras' renderers
# and the ground truth; the reflex-sim tool writes frames as PNG and the truth as JSON.
# Target: reflex_sim (+ executable reflex-sim).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG QUIET)
add_library(reflex_sim STATIC config.cpp field_map.cpp world.cpp simulator.cpp truth_json.cpp)
target_link_libraries(reflex_sim PUBLIC reflex_geometry reflex_colour_range reflex_shared yaml-cpp nlohmann_json::nlohmann_json)
reflex_target(reflex_sim)

add_executable(reflex-sim sim_main.cpp)
target_include_directories(reflex-sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(reflex-sim PRIVATE reflex_sim reflex_calibrate ${OpenCV_LIBS})  # --patches: reflex-calibrate's format
if(TARGET CLI11::CLI11)
  target_link_libraries(reflex-sim PRIVATE CLI11::CLI11)
endif()
reflex_target(reflex-sim)
