// reflex-latency's outputs: cyclictest 2.4's text (summary lines or the -h block) followed by
// reflex's own lines (all starting "# ", which cyclictest parsers skip), the JSON file
// (cyclictest's keys, plus "reflex"), and the PNG plot.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "linux_side/latency/measure.hpp"
#include "linux_side/latency/options.hpp"

namespace reflex::latency {

/// [non-rt] What cyclictest prints at exit for these options (-q: summary lines; -h: the block).
std::string format_final(const Options& o, const RunResult& r);
/// [non-rt] reflex's extra lines: percentiles, overruns, overhead, load, RT status.
std::string format_extras(const Options& o, const RunResult& r, const std::string& load_desc);
/// [non-rt] The JSON document (cyclictest 2.4's layout; "reflex" holds the extras).
nlohmann::ordered_json to_json(const Options& o, const RunResult& r, const std::string& load_desc, int return_code);
/// [non-rt] OSADL-style plot: latency (us, x) against sample count (log y), one curve per thread.
/// Runs /usr/bin/python3 with matplotlib.
Result<void> write_plot(const Options& o, const RunResult& r, const std::string& png_path, const std::string& load_desc);

}  // namespace reflex::latency
