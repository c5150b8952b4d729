reflex_test(NAME capture_v4l2_source_test SOURCES v4l2_source_test.cpp
            LIBS reflex_capture_v4l2_fake LABELS unit TIMEOUT 30)
reflex_test(NAME capture_v4l2_device_test SOURCES v4l2_device_test.cpp
            LIBS reflex_capture_v4l2 LABELS hardware TIMEOUT 60)
# GTEST_SKIP shows as "Skipped" in CTest, not as a pass.
set_tests_properties(capture_v4l2_device_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
