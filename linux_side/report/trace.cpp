// Trace file reading and writing (line-oriented text; see trace.hpp).
#include "linux_side/report/trace.hpp"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace reflex::report {

namespace {
long long ns(TimePoint t) { return static_cast<long long>(t.time_since_epoch().count()); }
TimePoint tp(long long v) { return TimePoint(Duration(v)); }
}  // namespace

std::string trace_header(const Trace& t) {
  std::ostringstream o;
  o << "# reflex-trace " << kTraceFormatVersion << "\n";
  o << "architecture " << t.architecture << "\n";
  if (!t.note.empty()) o << "note " << t.note << "\n";
  for (const auto& c : t.cameras) o << "camera " << c.name << " " << c.period.count() << "\n";
  for (const auto& p : t.processes)
    o << "process " << p.name << " " << p.camera << " " << p.tracker << " " << p.period.count() << " "
      << p.offset.count() << " " << p.priority << " " << (p.hard ? "hard" : "soft") << "\n";
  o << "# a process release_ns start_ns end_ns deadline_ns capture_ns arrival_ns frame_seq frames_skipped "
       "skipped_activations pixels flags found kind\n";
  return o.str();
}

std::string trace_line(const ActivationRecord& r) {
  char buf[320];
  std::snprintf(buf, sizeof buf, "a %u %lld %lld %lld %lld %lld %lld %" PRIu64 " %u %u %u %u %u %u\n", unsigned{r.process},
                ns(r.release), ns(r.start), ns(r.end), ns(r.deadline), ns(r.frame_capture), ns(r.frame_arrival), r.frame_seq,
                r.frames_skipped, r.skipped_activations, r.payload.pixels, unsigned{r.flags}, unsigned{r.payload.found},
                unsigned{r.kind});
  return buf;
}

namespace {

/// One activation line of a version-`version` file.
Result<ActivationRecord> parse_activation(std::istringstream& ls, int version) {
  ActivationRecord r;
  unsigned proc = 0, skipped = 0, sk_act = 0, pixels = 0, flags = 0, found = 0, kind = 0;
  long long rel = 0, st = 0, en = 0, dl = 0, cap = 0, arr = 0;
  std::uint64_t seq = 0;
  if (version == 1) {
    if (!(ls >> proc >> rel >> st >> en >> cap >> seq >> skipped >> sk_act >> pixels >> flags >> found))
      return fail(Errc::parse, "activation line needs 11 fields: process release start end capture frame_seq "
                               "frames_skipped skipped_activations pixels flags found");
    arr = cap;  // version 1 had one stamp: the frame's arrival in the pool
  } else if (!(ls >> proc >> rel >> st >> en >> dl >> cap >> arr >> seq >> skipped >> sk_act >> pixels >> flags >> found >> kind)) {
    return fail(Errc::parse, "activation line needs 14 fields: process release start end deadline capture arrival "
                             "frame_seq frames_skipped skipped_activations pixels flags found kind");
  }
  if (en < st) return fail(Errc::parse, "end before start");
  r.process = static_cast<std::uint16_t>(proc);
  r.release = tp(rel);
  r.start = tp(st);
  r.end = tp(en);
  r.deadline = tp(dl);
  r.frame_capture = tp(cap);
  r.frame_arrival = tp(arr);
  r.frame_seq = seq;
  r.frames_skipped = skipped;
  r.skipped_activations = sk_act;
  r.payload.pixels = pixels;
  r.flags = static_cast<std::uint16_t>(flags);
  r.payload.found = static_cast<std::uint8_t>(found);
  r.kind = static_cast<std::uint8_t>(kind);
  if (proc > 0xffff) return fail(Errc::parse, "process index out of range");
  return r;
}

}  // namespace

Result<void> write_trace(const Trace& t, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return Unexpected<Error>{errno_error(Errc::io, "cannot write trace " + path)};
  const auto h = trace_header(t);
  std::fwrite(h.data(), 1, h.size(), f);
  for (const auto& r : t.records) {
    const auto l = trace_line(r);
    std::fwrite(l.data(), 1, l.size(), f);
  }
  if (std::fclose(f) != 0) return Unexpected<Error>{errno_error(Errc::io, "writing trace " + path)};
  return {};
}

Result<Trace> parse_trace(const std::string& text, const std::string& file) {
  Trace t;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool magic = false;
  int version = 0;
  const auto bad = [&](const std::string& what) {
    return fail(Errc::parse, file + ":" + std::to_string(n) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    if (line.rfind("# reflex-trace ", 0) == 0) {
      const std::string v = line.substr(15);
      version = v == "1" ? 1 : v == "2" ? 2 : 0;
      if (version == 0)
        return bad("trace format version " + v + ", this reflex-report reads 1 and " + std::to_string(kTraceFormatVersion));
      magic = true;
      continue;
    }
    if (line[0] == '#') continue;
    if (!magic) return bad("not a reflex trace (the first line must be '# reflex-trace " + std::to_string(kTraceFormatVersion) + "')");
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    if (kind == "a") {
      auto r = parse_activation(ls, version);
      if (!r) return bad(r.error().message);
      if (r->process >= t.processes.size()) return bad("activation of undeclared process " + std::to_string(r->process));
      t.records.push_back(*r);
    } else if (kind == "architecture") {
      ls >> t.architecture;
    } else if (kind == "note") {
      std::getline(ls >> std::ws, t.note);
    } else if (kind == "camera") {
      TraceCamera c;
      long long p = 0;
      if (!(ls >> c.name >> p) || p <= 0) return bad("camera line: camera NAME PERIOD_NS");
      c.period = Duration(p);
      t.cameras.push_back(c);
    } else if (kind == "process") {
      TraceProcess p;
      long long per = 0, off = 0;
      std::string cls;
      if (!(ls >> p.name >> p.camera >> p.tracker >> per >> off >> p.priority >> cls) || per <= 0)
        return bad("process line: process NAME CAMERA TRACKER PERIOD_NS OFFSET_NS PRIORITY hard|soft");
      if (p.camera < 0 || static_cast<std::size_t>(p.camera) >= t.cameras.size())
        return bad("process " + p.name + ": undeclared camera " + std::to_string(p.camera));
      p.period = Duration(per);
      p.offset = Duration(off);
      p.hard = cls == "hard";
      t.processes.push_back(p);
    } else {
      return bad("unknown line kind '" + kind + "'");
    }
  }
  if (!magic) return fail(Errc::parse, file + ": empty or not a reflex trace");
  return t;
}

Result<Trace> read_trace(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(Errc::not_found, path + ": cannot open the trace file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_trace(ss.str(), path);
}

}  // namespace reflex::report
