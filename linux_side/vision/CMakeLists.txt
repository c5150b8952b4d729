# linux_side/vision/: colour classification (YMP lookup tables), the ball detector, region-growing
# trackers, obstacle scans, per-camera assets and the debug view. Target: reflex_vision. Every .cpp of the folder is part
# of it (globbed, so geometry/camera-model sources land without editing this file).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs highgui calib3d)
find_package(yaml-cpp REQUIRED)
file(GLOB REFLEX_VISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(reflex_vision STATIC ${REFLEX_VISION_SOURCES})
target_include_directories(reflex_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(reflex_vision PUBLIC reflex_geometry reflex_colour_range reflex_shared ${OpenCV_LIBS} yaml-cpp)
reflex_target(reflex_vision)

# Evaluation against the synthetic field (test oracle; not part of reflex_vision) and its tool. It
# scores the robot's own code path, so it builds on the pipeline's VisionAssets and TaskRunner.
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
add_library(reflex_vision_eval STATIC tool/sim_eval.cpp)
target_link_libraries(reflex_vision_eval PUBLIC reflex_vision reflex_sim reflex_tasks reflex_pipeline nlohmann_json::nlohmann_json)
reflex_target(reflex_vision_eval)
add_executable(reflex-vision-eval tool/eval_main.cpp)
target_link_libraries(reflex-vision-eval PRIVATE reflex_vision_eval CLI11::CLI11)
reflex_target(reflex-vision-eval)

# reflex-calibrate: patches, colour fitting, self masks, camera guidance (reflex_calibrate) and the
# tool (window and headless modes; frames from the pipeline's sources).
add_library(reflex_calibrate STATIC calibrate/patches.cpp calibrate/colour_fit.cpp calibrate/self_mask.cpp
            calibrate/guidance.cpp calibrate/session.cpp)
target_link_libraries(reflex_calibrate PUBLIC reflex_vision yaml-cpp)
reflex_target(reflex_calibrate)
add_executable(reflex-calibrate calibrate/calibrate_main.cpp)
target_link_libraries(reflex-calibrate PRIVATE reflex_calibrate reflex_pipeline nlohmann_json::nlohmann_json CLI11::CLI11)
reflex_target(reflex-calibrate)
