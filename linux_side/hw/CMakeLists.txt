# linux_side/hw: GPIO through libgpiod v1.6 — obstacle alarm output, activity pins, frame-trigger
# input — behind the GpioBackend seam. reflex_hw (real backend), reflex_hw_fake (in-memory chips).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod)

add_library(reflex_hw STATIC gpio.cpp gpio_libgpiod.cpp)
target_include_directories(reflex_hw PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(reflex_hw PUBLIC reflex_shared reflex_config PRIVATE PkgConfig::LIBGPIOD)
reflex_target(reflex_hw)

add_library(reflex_hw_fake STATIC gpio_fake.cpp)
target_link_libraries(reflex_hw_fake PUBLIC reflex_hw)
reflex_target(reflex_hw_fake)
