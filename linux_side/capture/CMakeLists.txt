# linux_side/capture: frame sources of the capture process. reflex_capture_v4l2: V4L2 cameras over
# the V4l2Io seam (real syscalls); reflex_capture_v4l2_fake: a driver-like fake for tests.
add_library(reflex_capture_v4l2 STATIC v4l2_source.cpp)
target_include_directories(reflex_capture_v4l2 PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(reflex_capture_v4l2 PUBLIC reflex_shared)
reflex_target(reflex_capture_v4l2)

add_library(reflex_capture_v4l2_fake STATIC v4l2_fake.cpp)
target_link_libraries(reflex_capture_v4l2_fake PUBLIC reflex_capture_v4l2)
reflex_target(reflex_capture_v4l2_fake)

# The colour-range convention (studio / full) and its conversions: used by every frame path that
# is not a camera (video files, PNGs, the simulator, the display) and by the colour calibration.
find_package(OpenCV 4 REQUIRED COMPONENTS core)
add_library(reflex_colour_range STATIC colour_range.cpp)
target_include_directories(reflex_colour_range PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_include_directories(reflex_colour_range SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(reflex_colour_range PUBLIC ${OpenCV_LIBS})
reflex_target(reflex_colour_range)
