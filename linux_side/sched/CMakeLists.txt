# linux_side/sched/: schedulability analysis (fixed-priority response-time analysis with offsets)
# — the admission check at start-up, the reports, the offset planner. Ordinary non-RT code.
# reflex_sched: the analysis on task models; reflex_sched_config: the task set of a robot.yaml.
add_library(reflex_sched STATIC rta.cpp)
target_link_libraries(reflex_sched PUBLIC reflex_shared)
reflex_target(reflex_sched)

add_library(reflex_sched_config STATIC config_model.cpp plan.cpp)
target_link_libraries(reflex_sched_config PUBLIC reflex_sched reflex_tasks reflex_pipeline_core)
reflex_target(reflex_sched_config)

find_package(CLI11 REQUIRED)
add_executable(reflex-plan plan_main.cpp)
target_link_libraries(reflex-plan PRIVATE reflex_sched_config reflex_report_sched CLI11::CLI11)
reflex_target(reflex-plan)
