// Activation trace files: the ActivationRecords (shared/activation.hpp) of every vision process,
// collected by the supervisor from the processes' logs and written as line-oriented text (one
// header block naming cameras and processes, then one line per activation) so that a trace can be
// written by hand for tests and read by any script. Format version 2; version 1 files (no
// deadline, one frame stamp) are still read.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "shared/activation.hpp"
#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::report {

struct TraceCamera {
  std::string name;
  Duration period{};
};

struct TraceProcess {
  std::string name;
  int camera = 0;
  std::string tracker;
  Duration period{};
  Duration offset{};
  int priority = 0;
  bool hard = false;
};

struct Trace {
  std::string architecture = "modular";   // modular | monolithic
  std::string note;                       // free text (config file, seed, emulation)
  std::vector<TraceCamera> cameras;
  std::vector<TraceProcess> processes;
  std::vector<ActivationRecord> records;  // in any order; the report sorts per process by start
};

inline constexpr int kTraceFormatVersion = 2;

/// [non-rt] Write the header block of a trace file (then append_record per activation).
std::string trace_header(const Trace& t);
/// [non-rt] One activation line.
std::string trace_line(const ActivationRecord& r);
/// [non-rt] Whole trace to a file.
Result<void> write_trace(const Trace& t, const std::string& path);
/// [non-rt] Parse a trace file; errors name file and line.
Result<Trace> read_trace(const std::string& path);
Result<Trace> parse_trace(const std::string& text, const std::string& file);

}  // namespace reflex::report
