# A program outside reflex, built against an installed reflex: find_package(reflex), then the
# RTAI-compatible API (reflex::rtai) and the CAMBADA RTDB C API (reflex::rtdb), from C.
cmake_minimum_required(VERSION 3.16)
project(reflex_consumer LANGUAGES C)
find_package(reflex 0.1 REQUIRED)
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE reflex::rtai reflex::rtdb)
target_compile_definitions(consumer PRIVATE REFLEX_CONF_DIR="${reflex_CONFIG_DIR}")
