# rt/dispatch/: the dispatcher — the paper's process manager (release rule, targets, overload
# policy). Target: reflex_dispatch.
add_library(reflex_dispatch INTERFACE)
target_link_libraries(reflex_dispatch INTERFACE reflex_shared)
