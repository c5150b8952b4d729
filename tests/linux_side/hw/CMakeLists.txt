find_package(yaml-cpp REQUIRED)
reflex_test(NAME hw_gpio_test SOURCES gpio_test.cpp LIBS reflex_hw_fake yaml-cpp LABELS unit TIMEOUT 30)
reflex_test(NAME hw_gpio_concurrency_test SOURCES gpio_concurrency_test.cpp LIBS reflex_hw_fake
            LABELS concurrency TIMEOUT 60)
reflex_test(NAME hw_gpio_sim_test SOURCES gpio_sim_test.cpp LIBS reflex_hw LABELS hardware TIMEOUT 30)
# GTEST_SKIP shows as "Skipped" in CTest, not as a pass.
set_tests_properties(hw_gpio_sim_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
