# Install into a temporary prefix, then build and run programs against it (find_package, pkg-config).
# It installs the whole build tree, so it depends on every installed target (built by `all`).
reflex_test(NAME integration_install_test SOURCES install_test.cpp LABELS integration no-asan TIMEOUT 300)
target_include_directories(integration_install_test PRIVATE ${PROJECT_SOURCE_DIR})  # tests/linux_side/rtdb/installed/installed_prefix.hpp
# no-asan: the external programs are plain C builds; linking them against ASan-instrumented
# libreflex_*.so would need the ASan runtime preloaded, which is not what is being tested.
target_compile_definitions(integration_install_test PRIVATE
  REFLEX_BUILD_DIR="${CMAKE_BINARY_DIR}"
  REFLEX_CONSUMER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/consumer"
  REFLEX_PKGCONFIG_PROG="${CMAKE_CURRENT_SOURCE_DIR}/pkgconfig_prog.c")
