# Tests of linux_side/rtdb (prefix rtdb_).
reflex_test(NAME rtdb_conf_test SOURCES rtdb_conf_test.cpp LIBS reflex_rtdb LABELS unit TIMEOUT 30)
target_compile_definitions(rtdb_conf_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

reflex_test(NAME rtdb_api_test SOURCES rtdb_api_test.cpp LIBS reflex_rtdb LABELS unit TIMEOUT 30)
target_compile_definitions(rtdb_api_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

reflex_test(NAME rtdb_c_api_test SOURCES rtdb_c_api_test.cpp c_api_check.c LIBS reflex_rtdb LABELS unit TIMEOUT 30)
target_compile_definitions(rtdb_c_api_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

reflex_test(NAME rtdb_concurrency_test SOURCES rtdb_concurrency_test.cpp LIBS reflex_rtdb
            LABELS concurrency TIMEOUT 60)

find_package(nlohmann_json 3 REQUIRED)
reflex_test(NAME rtdb_tool_test SOURCES rtdb_tool_test.cpp LIBS reflex_rtdb nlohmann_json::nlohmann_json
            LABELS integration TIMEOUT 60)
target_compile_definitions(rtdb_tool_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           REFLEX_RTDB_TOOL="$<TARGET_FILE:reflex-rtdb>")
add_dependencies(rtdb_tool_test reflex-rtdb)

# Programs written against CAMBADA's API, built with pkg-config against an installed reflex. It
# installs the whole build tree, so it depends on every installed target (built by `all`).
reflex_test(NAME rtdb_installed_test SOURCES rtdb_installed_test.cpp LABELS integration no-asan TIMEOUT 300)
# no-asan: the programs are plain builds against the installed (uninstrumented) libraries.
target_compile_definitions(rtdb_installed_test PRIVATE REFLEX_BUILD_DIR="${CMAKE_BINARY_DIR}"
                           REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           REFLEX_INSTALLED_SRC="${CMAKE_CURRENT_SOURCE_DIR}/installed")
target_include_directories(rtdb_installed_test PRIVATE ${PROJECT_SOURCE_DIR})
