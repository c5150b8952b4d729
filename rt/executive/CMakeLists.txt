# rt/executive/: the RT executive (reflex_executive), its stock host (reflex-executive) and the
# stats reader tool (reflex-exec-stats). Modules register with REFLEX_RT_MODULE; the built-in
# ones live in an OBJECT library so that the linker keeps their registrations.
add_library(reflex_executive STATIC executive.cpp module.cpp config.cpp stats_reader.cpp)
target_link_libraries(reflex_executive PUBLIC reflex_rt reflex_rt_hygiene reflex_shared PRIVATE reflex_config)
reflex_target(reflex_executive)

add_library(reflex_executive_builtin_modules OBJECT builtin_modules.cpp)
target_link_libraries(reflex_executive_builtin_modules PUBLIC reflex_executive)
reflex_target(reflex_executive_builtin_modules)

add_executable(reflex-executive executive_main.cpp)
target_link_libraries(reflex-executive PRIVATE reflex_executive reflex_executive_builtin_modules)
reflex_target(reflex-executive)

add_executable(reflex-exec-stats exec_stats_main.cpp)
target_link_libraries(reflex-exec-stats PRIVATE reflex_executive)
reflex_target(reflex-exec-stats)
