# linux_side/pipeline: the vision pipeline — config, dispatcher, traces (reflex_pipeline_core,
# no process machinery, unit-testable) and the processes behind reflex-vision (reflex_pipeline).
find_package(yaml-cpp REQUIRED)

add_library(reflex_pipeline_core STATIC config.cpp dispatcher.cpp)
target_link_libraries(reflex_pipeline_core PUBLIC reflex_shared reflex_config reflex_dispatch reflex_vision)
target_link_libraries(reflex_pipeline_core PUBLIC reflex_hw reflex_capture_v4l2)  # gpio:, cameras.*.controls
reflex_target(reflex_pipeline_core)

# The processes behind reflex-vision (supervisor, capture, RT executive host, soft trackers,
# monolithic loops, display) — everything but main().
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_library(reflex_pipeline STATIC runtime.cpp work.cpp sources.cpp supervisor.cpp capture.cpp soft.cpp monolithic.cpp
            display.cpp)
target_link_libraries(reflex_pipeline PUBLIC reflex_pipeline_core reflex_report reflex_vision reflex_geometry
                      reflex_sim reflex_rtdb reflex_executive reflex_rt ${OpenCV_LIBS})
target_link_libraries(reflex_pipeline PUBLIC reflex_capture_v4l2)  # cameras.*.source: v4l2
reflex_target(reflex_pipeline)

# The executive host registers its module (REFLEX_RT_MODULE) at static initialisation: an OBJECT
# library keeps it from being dropped by the linker.
add_library(reflex_pipeline_exec_host OBJECT executive_host.cpp)
target_link_libraries(reflex_pipeline_exec_host PUBLIC reflex_pipeline)
reflex_target(reflex_pipeline_exec_host)

find_package(CLI11 REQUIRED)
add_executable(reflex-vision main.cpp)
target_link_libraries(reflex-vision PRIVATE reflex_pipeline reflex_pipeline_exec_host reflex_team CLI11::CLI11)
add_dependencies(reflex-vision reflex-bridge)  # started by the supervisor when the config names a team
reflex_target(reflex-vision)
