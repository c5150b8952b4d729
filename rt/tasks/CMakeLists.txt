# rt/tasks/: the hard tasks of reflex-vision as RT executive modules, and the work every vision
# task shares. reflex_tasks: TaskRunner (tracker + cost emulation + RTDB item; [rt-safe] run()).
# reflex_tasks_camera (OBJECT, so the linker keeps its REFLEX_RT_MODULE registration): the
# per-camera executive task — dispatcher + hard obstacle scan — and the executive role.
add_library(reflex_tasks STATIC task_runner.cpp placement.cpp)
target_link_libraries(reflex_tasks PUBLIC reflex_pipeline_core reflex_vision reflex_rtdb reflex_shared)
reflex_target(reflex_tasks)

add_library(reflex_tasks_camera OBJECT camera_task.cpp)
target_link_libraries(reflex_tasks_camera PUBLIC reflex_tasks reflex_executive reflex_dispatch reflex_hw)
reflex_target(reflex_tasks_camera)
