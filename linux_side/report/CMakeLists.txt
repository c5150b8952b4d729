# linux_side/report: activation traces (format, reader/writer), the paper's tables computed from
# them, Perfetto export and histogram plots (reflex_report); the schedulability of a process table
# from a trace (reflex_report_sched, on linux_side/sched), and the reflex-report tool.
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
add_library(reflex_report STATIC trace.cpp analysis.cpp)
target_link_libraries(reflex_report PUBLIC reflex_shared nlohmann_json::nlohmann_json)
reflex_target(reflex_report)

add_library(reflex_report_sched STATIC schedulability.cpp)
target_link_libraries(reflex_report_sched PUBLIC reflex_report reflex_sched_config)
reflex_target(reflex_report_sched)

add_executable(reflex-report main.cpp)
target_link_libraries(reflex-report PRIVATE reflex_report_sched CLI11::CLI11)
reflex_target(reflex-report)
