find_package(nlohmann_json 3 REQUIRED)
reflex_test(NAME rtcheck_test SOURCES rtcheck_test.cpp
            LIBS reflex_rtcheck nlohmann_json::nlohmann_json LABELS unit TIMEOUT 60)
target_compile_definitions(rtcheck_test PRIVATE REFLEX_RTCHECK_BIN="$<TARGET_FILE:reflex-rtcheck>" REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(rtcheck_test reflex-rtcheck)
