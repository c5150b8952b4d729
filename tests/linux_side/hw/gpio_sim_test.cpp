// The libgpiod backend against a real GPIO chip: a gpio-sim chip made through configfs
// (Linux >= 5.17, CONFIG_GPIO_SIM). Skips with the reason where the kernel does not offer it.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "linux_side/hw/gpio.hpp"

using namespace reflex;
using namespace reflex::hw;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

const fs::path kSim = "/sys/kernel/config/gpio-sim";

bool write_file(const fs::path& p, const std::string& v) {
  std::ofstream f(p);
  f << v;
  f.flush();
  return static_cast<bool>(f);
}
std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  std::string s;
  std::getline(f, s);
  return s;
}

struct SimChip {
  fs::path dir;
  std::string chip_name, dev_name;
  bool ok = false;
  SimChip() {
    dir = kSim / ("reflex-test-" + std::to_string(::getpid()));
    if (::mkdir(dir.c_str(), 0755) != 0) return;
    if (::mkdir((dir / "bank0").c_str(), 0755) != 0) return;
    if (!write_file(dir / "bank0" / "num_lines", "8") || !write_file(dir / "bank0" / "label", "reflex-sim")) return;
    if (!write_file(dir / "live", "1")) return;
    chip_name = read_file(dir / "bank0" / "chip_name");
    dev_name = read_file(dir / "dev_name");
    ok = !chip_name.empty();
  }
  ~SimChip() {
    (void)write_file(dir / "live", "0");
    ::rmdir((dir / "bank0").c_str());
    ::rmdir(dir.c_str());
  }
  fs::path line_dir(unsigned n) const {
    return fs::path("/sys/devices/platform") / dev_name / chip_name / ("sim_gpio" + std::to_string(n));
  }
};

}  // namespace

TEST(GpioSim, AlarmAndActivityDriveARealChipAndTriggerSeesEdges) {
  if (!fs::exists(kSim))
    GTEST_SKIP() << kSim << " missing: the kernel has no gpio-sim (modprobe gpio-sim; needs CONFIG_GPIO_SIM and configfs)";
  SimChip sim;
  if (!sim.ok) GTEST_SKIP() << "could not create a gpio-sim chip under " << kSim << " (need root)";
  auto gpio = make_libgpiod_backend();
  for (const std::string& spec : {sim.chip_name, std::string("/dev/") + sim.chip_name, std::string("reflex-sim")}) {
    auto p = ActivityPin::create(gpio, LineSpec{spec, 1, false}, "Avoid_Fr");
    ASSERT_TRUE(p) << spec << ": " << p.error().message;
    ASSERT_EQ((*p)->begin(), GpioError::ok);
    EXPECT_EQ(read_file(sim.line_dir(1) / "value"), "1") << spec;
    ASSERT_EQ((*p)->end(), GpioError::ok);
    EXPECT_EQ(read_file(sim.line_dir(1) / "value"), "0") << spec;
  }
  auto alarm = ObstacleAlarm::create(gpio, GpioConfig::Alarm{{sim.chip_name, 2, false}, 0.5f, 0.5f}, 1);
  ASSERT_TRUE(alarm) << alarm.error().message;
  ASSERT_TRUE(*(*alarm)->report(0, 0.3f));
  EXPECT_EQ(read_file(sim.line_dir(2) / "value"), "1");
  // The same line again: busy, naming its owner.
  auto busy = ActivityPin::create(gpio, LineSpec{sim.chip_name, 2, false}, "X");
  ASSERT_FALSE(busy);
  EXPECT_EQ(busy.error().code, Errc::busy);
  EXPECT_NE(busy.error().message.find("reflex-obstacle-alarm"), std::string::npos) << busy.error().message;

  auto trig = FrameTrigger::create(gpio, GpioConfig::Trigger{{sim.chip_name, 3, false}, Edge::rising}, "front");
  ASSERT_TRUE(trig) << trig.error().message;
  ASSERT_TRUE(write_file(sim.line_dir(3) / "pull", "pull-up"));  // a rising edge on the input
  auto w = (*trig)->wait(0, monotonic_now() + 2s);
  EXPECT_EQ(w.status, exec::WaitStatus::signalled);
  EXPECT_EQ(w.seq, 1u);
}
