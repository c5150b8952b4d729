# Tests of the camera geometry and the synthetic field.
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
find_package(nlohmann_json REQUIRED)
reflex_test(NAME sim_geometry_test SOURCES geometry_test.cpp LIBS reflex_geometry ${OpenCV_LIBS} LABELS unit TIMEOUT 60)
target_compile_definitions(sim_geometry_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_test(NAME sim_world_test SOURCES sim_test.cpp LIBS reflex_sim LABELS unit TIMEOUT 120)
target_compile_definitions(sim_world_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_test(NAME sim_alloc_test SOURCES alloc_test.cpp LIBS reflex_sim LABELS unit TIMEOUT 60)
target_compile_definitions(sim_alloc_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_test(NAME sim_tool_test SOURCES tool_test.cpp LIBS nlohmann_json::nlohmann_json LABELS integration TIMEOUT 60)
target_compile_definitions(sim_tool_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  REFLEX_SIM_BIN="$<TARGET_FILE:reflex-sim>")
add_dependencies(sim_tool_test reflex-sim)
