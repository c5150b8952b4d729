// TraceCollector (see collector.hpp).
#include "linux_side/pipeline/collector.hpp"

#include <cerrno>
#include <cstring>

namespace reflex::pipeline {

TraceCollector::TraceCollector(report::Trace trace, std::vector<ActivationLog> logs, std::size_t memory_records)
    : trace_(std::move(trace)), logs_(std::move(logs)), cap_(memory_records < 1 ? 1 : memory_records) {
  trace_.records.clear();
  trace_.records.reserve(std::min<std::size_t>(cap_, 1u << 16));
}

TraceCollector::~TraceCollector() { close(); }

bool TraceCollector::open_file(const std::string& path, std::string& error) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) {
    error = "cannot write trace " + path + ": " + std::strerror(errno);
    return false;
  }
  std::fputs(report::trace_header(trace_).c_str(), file_);
  return true;
}

void TraceCollector::drain() {
  ActivationRecord r;
  for (auto& log : logs_)
    while (log.try_pop(r)) {
      ++collected_;
      if (file_) std::fputs(report::trace_line(r).c_str(), file_);
      if (trace_.records.size() < cap_) {
        trace_.records.push_back(r);
      } else {
        trace_.records[next_] = r;  // forget the oldest
        next_ = (next_ + 1) % cap_;
        ++forgotten_;
      }
    }
}

void TraceCollector::close() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace reflex::pipeline
