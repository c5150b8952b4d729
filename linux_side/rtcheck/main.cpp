// reflex-rtcheck: preflight of a robot (or any machine) for reflex's hard tasks. Prints one line
// per item — OK / warn / FAIL with the fix — or --json; exit code 0 all OK, 1 warnings, 2 failures.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "linux_side/rtcheck/rtcheck.hpp"

int main(int argc, char** argv) {
  using namespace reflex::rtcheck;
  CLI::App app{"reflex-rtcheck: is this machine ready for reflex's hard real-time tasks?"};
  std::string config, gpio, root = "/";
  bool json = false;
  app.add_option("--config", config, "robot config (default: config/robot.yaml, else /etc/reflex/robot.yaml)");
  app.add_option("--gpio", gpio, "GPIO config with a gpio: section (default: config/gpio.yaml if present; "
                                 "a gpio: section of --config is used otherwise)");
  app.add_option("--root", root, "read /proc, /sys and /dev under this directory (tests, or a mounted robot image)");
  app.add_flag("--json", json, "machine-readable output");
  CLI11_PARSE(app, argc, argv);

  namespace fs = std::filesystem;
  std::error_code ec;
  if (config.empty()) {
    for (const char* p : {"config/robot.yaml", "/etc/reflex/robot.yaml"})
      if (fs::exists(p, ec)) {
        config = p;
        break;
      }
  }
  if (gpio.empty()) {
    const fs::path near = config.empty() ? fs::path("config/gpio.yaml") : fs::path(config).parent_path() / "gpio.yaml";
    if (fs::exists(near, ec)) gpio = near.string();
  }
  auto needs = load_needs(config, gpio);
  if (!needs) {
    std::fprintf(stderr, "reflex-rtcheck: %s\n", needs.error().message.c_str());
    return 3;
  }
  Options opt;
  opt.root = root;
  opt.needs = *needs;
  const auto checks = run_checks(opt);
  const std::string out = json ? format_json(checks, opt) : format_table(checks);
  std::fputs(out.c_str(), stdout);
  return static_cast<int>(worst(checks));
}
