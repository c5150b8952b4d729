# linux_side/capture: frame sources of the capture process. reflex_capture_v4l2: V4L2 cameras over
# the V4l2Io seam (real syscalls); reflex_capture_v4l2_fake: a driver-like fake for tests.
add_library(reflex_capture_v4l2 STATIC v4l2_source.cpp)
target_include_directories(reflex_capture_v4l2 PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(reflex_capture_v4l2 PUBLIC reflex_shared)
reflex_target(reflex_capture_v4l2)

add_library(reflex_capture_v4l2_fake STATIC v4l2_fake.cpp)
target_link_libraries(reflex_capture_v4l2_fake PUBLIC reflex_capture_v4l2)
reflex_target(reflex_capture_v4l2_fake)
