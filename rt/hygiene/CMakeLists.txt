# rt/hygiene/: process-wide RT set-up and inspection (cpu_dma_latency, throttling, limits).
# nlohmann/json is header-only under the system include path; nothing to link.
add_library(reflex_rt_hygiene STATIC hygiene.cpp)
target_link_libraries(reflex_rt_hygiene PUBLIC reflex_rt)
reflex_target(reflex_rt_hygiene)
