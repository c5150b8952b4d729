// The one collector of a run's activation records: drains every process's ActivationLog (the
// supervisor is each trace ring's only consumer), streams each record to the --trace file as it
// comes, and keeps at most `memory_records` of them in memory for the exit tables and the
// experiment's figures — a run that lasts until Ctrl-C uses bounded memory; records it had to
// forget are counted (the file still has them). [non-rt].
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "linux_side/report/trace.hpp"
#include "shared/activation.hpp"

namespace reflex::pipeline {

class TraceCollector {
 public:
  /// `trace` carries the header (cameras, processes, note); `logs` one per process.
  TraceCollector(report::Trace trace, std::vector<ActivationLog> logs, std::size_t memory_records);
  ~TraceCollector();
  TraceCollector(const TraceCollector&) = delete;
  TraceCollector& operator=(const TraceCollector&) = delete;

  /// Stream to `path` from now on (header first). False, with the reason in `error`, if it
  /// cannot be written.
  bool open_file(const std::string& path, std::string& error);
  /// Move every pending record out of the rings.
  void drain();
  /// Close the file (flushes).
  void close();

  /// The records kept in memory (at most memory_records, the newest), in no particular order.
  const report::Trace& trace() const noexcept { return trace_; }
  std::uint64_t collected() const noexcept { return collected_; }
  std::uint64_t forgotten() const noexcept { return forgotten_; }

 private:
  report::Trace trace_;
  std::vector<ActivationLog> logs_;
  std::size_t cap_;
  std::size_t next_ = 0;  // ring position once full
  std::uint64_t collected_ = 0, forgotten_ = 0;
  std::FILE* file_ = nullptr;
};

}  // namespace reflex::pipeline
