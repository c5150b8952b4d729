# linux_side/geometry/: camera models (OpenCV calibration files, undistortion) and the one
# image-to-ground model (GroundModel) the trackers, the simulator and the evaluator share.
# Target: reflex_geometry. Its own small library so the simulator and the trackers share it
# without depending on the rest of the vision library.
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
add_library(reflex_geometry STATIC camera_model.cpp ground_model.cpp)
target_include_directories(reflex_geometry SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(reflex_geometry PUBLIC reflex_shared ${OpenCV_LIBS})
reflex_target(reflex_geometry)
