// pman.conf: CAMBADA's process table file, one process per line in five columns
//   name  period  phase  deadline  priority      # comment
// (period and phase in ticks, deadline in microseconds after the release, priority the SCHED_FIFO
// priority the master's linux_sched_fifo gives it). Read with every error as "file:line: message";
// CAMBADA's masters read it with fscanf and stop silently at the first comment.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "shared/error.hpp"

namespace reflex::pman {

struct ProcessEntry {
  std::string name;        // at most PNAME_LEN (32) characters, one word
  int period = 1;          // ticks, >= 1
  int phase = 0;           // ticks, >= 0
  int deadline_us = 0;     // >= 1
  int priority = 0;        // 0..99
  int line = 0;
};

/// [non-rt] Parse pman.conf text; `file` names it in messages. At most PROC_TABLE_SIZE (20) entries.
Result<std::vector<ProcessEntry>> parse_pman_conf(std::string_view text, std::string_view file);

/// [non-rt] Read and parse a file.
Result<std::vector<ProcessEntry>> read_pman_conf(const std::string& path);

}  // namespace reflex::pman
