# linux_side/config/: the one YAML reader every config loader uses (reflex_config).
find_package(yaml-cpp REQUIRED)
add_library(reflex_config STATIC yaml_reader.cpp)
target_link_libraries(reflex_config PUBLIC reflex_shared yaml-cpp)
reflex_target(reflex_config)
