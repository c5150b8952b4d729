// reflex-sim writes PNGs of both cameras and a JSON ground truth that parses, and --json prints
// a summary.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

std::string run(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  status = ::pclose(p);
  return out;
}

TEST(SimTool, WritesPngsAndTruth) {
  const fs::path dir = fs::temp_directory_path() / ("reflex_sim_tool_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  int status = -1;
  const std::string out = run(std::string(REFLEX_SIM_BIN) + " --config " REFLEX_SOURCE_DIR "/config/sim.yaml -n 3 --every 5 --json -o " +
                                  dir.string(),
                              status);
  ASSERT_EQ(status, 0) << out;
  const auto summary = nlohmann::json::parse(out);
  EXPECT_EQ(summary["frames"], 3);
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "front_%04d.png", i);
    EXPECT_GT(fs::file_size(dir / name), 1000u);
    std::snprintf(name, sizeof name, "omni_%04d.png", i);
    EXPECT_GT(fs::file_size(dir / name), 1000u);
  }
  std::ifstream f(dir / "truth.json");
  const auto truth = nlohmann::json::parse(f);
  ASSERT_EQ(truth.size(), 3u);
  EXPECT_EQ(truth[0]["objects"][0]["kind"], "ball");
  EXPECT_TRUE(truth[2]["objects"][0]["front"].contains("visible"));
  fs::remove_all(dir);

  const std::string bad = run(std::string(REFLEX_SIM_BIN) + " --config /nonexistent.yaml 2>&1", status);
  EXPECT_NE(status, 0);
  EXPECT_NE(bad.find("/nonexistent.yaml"), std::string::npos) << bad;
}
