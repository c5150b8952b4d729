# linux_side/pipeline: the vision pipeline — config, dispatcher, traces (reflex_pipeline_core,
# no process machinery, unit-testable) and the processes behind reflex-vision (reflex_pipeline).
find_package(yaml-cpp REQUIRED)

add_library(reflex_pipeline_core STATIC config.cpp dispatcher.cpp)
target_link_libraries(reflex_pipeline_core PUBLIC reflex_shared reflex_vision yaml-cpp)
reflex_target(reflex_pipeline_core)
