// Activation traces: one TraceRecord per activation of every vision process (release, start, end,
// the frame used, frames and activations skipped, flags), written into per-process rings in shm
// by the process itself and collected by the supervisor into a trace file that reflex-report
// reads. TraceRecord is trivially copyable with a fixed layout; the file is line-oriented text
// (one header block naming cameras and processes, then one line per activation) so that a trace
// can be written by hand for tests and read by any script.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::report {

enum TraceFlags : std::uint8_t {
  kTraceNone = 0,
  kTraceWatchdog = 1u << 0,   // released by the watchdog (no frame arrived in time)
  kTraceNoFrame = 1u << 1,    // no frame could be attached (pool empty / error)
  kTraceCoalesced = 1u << 2,  // earlier pending activations were folded into this one
  kTraceOverrun = 1u << 3,    // the process was still busy at one or more of its releases before this one
  kTraceMonolithic = 1u << 4, // an iteration of a monolithic Frontvision/Omnivision loop
};

/// One activation. Times on reflex::Clock (shared by all processes of the machine).
struct TraceRecord {
  TimePoint release{};              // dispatcher released it (monolithic: the frame's arrival)
  TimePoint start{};                // the process began working on it
  TimePoint end{};                  // results written
  TimePoint capture{};              // capture time of the frame used
  std::uint64_t frame_seq = 0;      // sequence number of the frame used
  std::uint32_t frames_skipped = 0; // frames of its camera it did not see beyond its period since its previous activation
  std::uint32_t skipped_activations = 0;  // its releases dropped (busy) since its previous activation
  std::uint32_t pixels = 0;         // work done (pixels visited)
  std::uint16_t process = 0;        // index in the process table
  std::uint8_t flags = 0;           // TraceFlags
  std::uint8_t found = 0;           // the tracked object was found
};
static_assert(std::is_trivially_copyable_v<TraceRecord>);
static_assert(sizeof(TraceRecord) == 56);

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
  std::vector<TraceRecord> records;       // in any order; the report sorts per process by start
};

inline constexpr int kTraceFormatVersion = 1;

/// [non-rt] Write the header block of a trace file (then append_record per activation).
std::string trace_header(const Trace& t);
/// [non-rt] One activation line.
std::string trace_line(const TraceRecord& r);
/// [non-rt] Whole trace to a file.
Result<void> write_trace(const Trace& t, const std::string& path);
/// [non-rt] Parse a trace file; errors name file and line.
Result<Trace> read_trace(const std::string& path);
Result<Trace> parse_trace(const std::string& text, const std::string& file);

}  // namespace reflex::report
