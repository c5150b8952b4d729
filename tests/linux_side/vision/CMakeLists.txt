# Vision tests: colour tables against a float YMP oracle, calibration files, trackers on painted
# scenes and on the synthetic field's ground truth (truth_*), frame checks (run under ASan).
file(GLOB VISION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${VISION_TESTS})
  get_filename_component(n ${src} NAME_WE)
  if(n MATCHES "^truth_")
    reflex_test(NAME vision_${n} SOURCES ${src} LIBS reflex_vision_eval LABELS unit TIMEOUT 600)
    set_tests_properties(vision_${n} PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  else()
    reflex_test(NAME vision_${n} SOURCES ${src} LIBS reflex_vision LABELS unit TIMEOUT 120)
  endif()
  set_tests_properties(vision_${n} PROPERTIES ENVIRONMENT "REFLEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
# reflex-calibrate end to end (with reflex-sim writing its patches).
find_package(nlohmann_json REQUIRED)
target_link_libraries(vision_calibrate_tool_test PRIVATE nlohmann_json::nlohmann_json reflex_calibrate)  # reads the patches it wrote
target_compile_definitions(vision_calibrate_tool_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           REFLEX_CALIBRATE_BIN="$<TARGET_FILE:reflex-calibrate>" REFLEX_SIM_BIN="$<TARGET_FILE:reflex-sim>")
add_dependencies(vision_calibrate_tool_test reflex-calibrate reflex-sim)
set_tests_properties(vision_calibrate_tool_test PROPERTIES LABELS integration)
# Colour fitting is in reflex-calibrate's library.
target_link_libraries(vision_colour_fit_test PRIVATE reflex_calibrate)
