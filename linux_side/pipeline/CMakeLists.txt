# linux_side/pipeline: reflex-vision's ordinary processes. reflex_pipeline_core: the robot config,
# the runtime table and pipeline region, the vision assets and the role context (no process
# machinery, unit-testable; the RT executive in rt/tasks builds on it). reflex_pipeline: the
# supervisor (children, collector, health, summary), capture, soft trackers, monolithic loops,
# display.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui)
find_package(nlohmann_json 3 REQUIRED)

add_library(reflex_pipeline_core STATIC config.cpp runtime.cpp assets.cpp role.cpp)
target_link_libraries(reflex_pipeline_core PUBLIC reflex_shared reflex_config reflex_dispatch reflex_vision reflex_geometry
                      reflex_rtdb reflex_hw reflex_capture_v4l2)
reflex_target(reflex_pipeline_core)

add_library(reflex_pipeline STATIC preflight.cpp signal_wait.cpp children.cpp collector.cpp health.cpp summary.cpp supervisor.cpp
            sources.cpp sim_truth.cpp capture.cpp soft.cpp external.cpp pman_publish.cpp monolithic.cpp display.cpp)
target_link_libraries(reflex_pipeline PUBLIC reflex_pipeline_core reflex_tasks reflex_sched_config reflex_team reflex_report reflex_sim reflex_rt
                      reflex_pman_core
                      nlohmann_json::nlohmann_json ${OpenCV_LIBS})
reflex_target(reflex_pipeline)

find_package(CLI11 REQUIRED)
add_executable(reflex-vision main.cpp)
target_link_libraries(reflex-vision PRIVATE reflex_pipeline reflex_tasks_camera reflex_team CLI11::CLI11)
add_dependencies(reflex-vision reflex-bridge)  # started by the supervisor when the config names a team
reflex_target(reflex-vision)
