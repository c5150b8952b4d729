// Obstacle alarm, activity pins, frame trigger and the `gpio:` config section.
#include "linux_side/hw/gpio.hpp"


#include <cmath>

namespace reflex::hw {
namespace {

LineSpec read_line(const config::Node& n, const std::string& default_chip,
                   std::initializer_list<std::string_view> allowed) {
  n.expect_map("{chip: ..., line: N}");
  n.allow_keys(allowed);
  LineSpec s;
  s.chip = n["chip"] ? n["chip"].str() : default_chip;
  if (s.chip.empty()) n["chip"].fail("missing (and no gpio.chip default)");
  s.line = static_cast<unsigned>(n.need("line").integer(0, 1023));
  if (auto a = n["active_low"]) s.active_low = a.boolean();
  return s;
}

GpioConfig read_gpio(const config::Node& g) {
  GpioConfig cfg;
  if (!g) return cfg;
  g.expect_map();
  g.allow_keys({"chip", "obstacle_alarm", "activity", "frame_trigger"});
  const std::string chip = g["chip"] ? g["chip"].str() : "";
  if (const auto a = g["obstacle_alarm"]) {
    GpioConfig::Alarm al;
    al.line = read_line(a, chip, {"chip", "line", "active_low", "distance_m", "release_m"});
    if (auto d = a["distance_m"]) al.distance_m = static_cast<float>(d.number());
    al.release_m = a["release_m"] ? static_cast<float>(a["release_m"].number()) : al.distance_m * 1.1f;
    if (!(al.distance_m > 0.f)) (a["distance_m"] ? a["distance_m"] : a).fail("must be > 0 (metres)");
    if (al.release_m < al.distance_m) (a["release_m"] ? a["release_m"] : a).fail("must be >= distance_m");
    cfg.obstacle_alarm = al;
  }
  if (const auto act = g["activity"]) {
    act.expect_map("task: {chip, line}");
    for (const auto& [k, v] : act.entries()) cfg.activity[k.str()] = read_line(v, chip, {"chip", "line", "active_low"});
  }
  if (const auto tr = g["frame_trigger"]) {
    tr.expect_map("camera: {chip, line, edge}");
    for (const auto& [k, v] : tr.entries()) {
      GpioConfig::Trigger t;
      t.line = read_line(v, chip, {"chip", "line", "active_low", "edge"});
      if (auto e = v["edge"]) t.edge = e.choice<Edge>({{"rising", Edge::rising}, {"falling", Edge::falling}, {"both", Edge::both}});
      cfg.frame_trigger[k.str()] = t;
    }
  }
  // One line, one role: two roles on the same pin would fight over it.
  std::map<std::pair<std::string, unsigned>, std::string> used;
  auto claim = [&](const LineSpec& s, const std::string& role) {
    auto [it, fresh] = used.emplace(std::make_pair(s.chip, s.line), role);
    if (!fresh) g[role].fail("line " + s.chip + ":" + std::to_string(s.line) + " is already gpio." + it->second);
  };
  if (cfg.obstacle_alarm) claim(cfg.obstacle_alarm->line, "obstacle_alarm");
  for (const auto& [t, s] : cfg.activity) claim(s, "activity." + t);
  for (const auto& [c, t] : cfg.frame_trigger) claim(t.line, "frame_trigger." + c);
  return cfg;
}

}  // namespace

Result<GpioConfig> parse_gpio_config(const config::Node& g) {
  GpioConfig cfg;
  auto r = config::guard(g.file(), [&] { cfg = read_gpio(g); });
  if (!r) return Unexpected<Error>{r.error()};
  return cfg;
}

Result<GpioConfig> load_gpio_config(const std::string& file) {
  auto doc = config::Document::load_file(file);
  if (!doc) return Unexpected<Error>{doc.error()};
  GpioConfig cfg;
  auto r = config::guard(file, [&] {
    doc->root().allow_keys({"gpio"});
    cfg = read_gpio(doc->root()["gpio"]);
  });
  if (!r) return Unexpected<Error>{r.error()};
  return cfg;
}

// --- ObstacleAlarm ---

Result<std::unique_ptr<ObstacleAlarm>> ObstacleAlarm::create(std::shared_ptr<GpioBackend> gpio,
                                                             const GpioConfig::Alarm& cfg, unsigned reporters) {
  if (reporters == 0 || reporters > kMaxReporters)
    return fail(Errc::invalid_argument, "obstacle alarm: reporters " + std::to_string(reporters) + " out of 1..8");
  auto l = gpio->request_output(cfg.line.chip, cfg.line.line, cfg.line.active_low, false, "reflex-obstacle-alarm");
  if (!l) return Unexpected<Error>{Error{l.error().code, "gpio.obstacle_alarm: " + l.error().message}};
  std::unique_ptr<ObstacleAlarm> a(new ObstacleAlarm());
  a->gpio_ = std::move(gpio);
  a->line_ = *l;
  a->cfg_ = cfg;
  a->reporters_ = reporters;
  return a;
}

ObstacleAlarm::~ObstacleAlarm() {
  if (gpio_) {
    (void)gpio_->set(line_, false);
    gpio_->release_line(line_);
  }
}

Expected<bool, GpioError> ObstacleAlarm::report(unsigned who, float nearest_m) noexcept {
  if (who >= reporters_) return unexpected(GpioError::io);  // our caller's bug; never write
  const std::uint32_t bit = 1u << who;
  const bool was_near = (near_mask_.load(std::memory_order_relaxed) & bit) != 0;
  const bool seen = std::isfinite(nearest_m) && nearest_m > 0.f;
  const bool near = seen && (nearest_m < cfg_.distance_m || (was_near && nearest_m <= cfg_.release_m));
  if (near == was_near) return raised();
  if (near) near_mask_.fetch_or(bit, std::memory_order_acq_rel);
  else near_mask_.fetch_and(~bit, std::memory_order_acq_rel);
  // Drive the line to the combined state; if another reporter changed the mask meanwhile, drive
  // again, so the last write always matches the final mask (no lock between the hard tasks).
  for (;;) {
    const std::uint32_t m = near_mask_.load(std::memory_order_acquire);
    const bool want = m != 0;
    const bool before = raised_.exchange(want, std::memory_order_acq_rel);
    if (gpio_->set(line_, want) != 0) {
      errors_.fetch_add(1, std::memory_order_relaxed);
      return unexpected(GpioError::io);
    }
    if (want && !before) raises_.fetch_add(1, std::memory_order_relaxed);
    if (near_mask_.load(std::memory_order_acquire) == m) return want;
  }
}

// --- ActivityPin ---

Result<std::unique_ptr<ActivityPin>> ActivityPin::create(std::shared_ptr<GpioBackend> gpio, const LineSpec& line,
                                                         const std::string& task) {
  auto l = gpio->request_output(line.chip, line.line, line.active_low, false, "reflex-" + task);
  if (!l) return Unexpected<Error>{Error{l.error().code, "gpio.activity." + task + ": " + l.error().message}};
  std::unique_ptr<ActivityPin> p(new ActivityPin());
  p->gpio_ = std::move(gpio);
  p->line_ = *l;
  return p;
}

ActivityPin::~ActivityPin() {
  if (gpio_) gpio_->release_line(line_);
}

// --- FrameTrigger ---

Result<std::unique_ptr<FrameTrigger>> FrameTrigger::create(std::shared_ptr<GpioBackend> gpio,
                                                           const GpioConfig::Trigger& cfg, const std::string& camera) {
  auto l = gpio->request_edges(cfg.line.chip, cfg.line.line, cfg.line.active_low, cfg.edge, "reflex-trigger-" + camera);
  if (!l) return Unexpected<Error>{Error{l.error().code, "gpio.frame_trigger." + camera + ": " + l.error().message}};
  std::unique_ptr<FrameTrigger> t(new FrameTrigger());
  t->gpio_ = std::move(gpio);
  t->line_ = *l;
  return t;
}

FrameTrigger::~FrameTrigger() {
  if (gpio_) gpio_->release_line(line_);
}

exec::EventWait FrameTrigger::wait(std::uint64_t last, TimePoint deadline) noexcept {
  for (;;) {
    const auto c = count_.load(std::memory_order_acquire);
    if (c != last) return {exec::WaitStatus::signalled, c};
    TimePoint when{};
    switch (gpio_->wait_edge(line_, deadline, when)) {
      case EdgeWait::event:
        last_edge_ns_.store(when.time_since_epoch().count(), std::memory_order_relaxed);
        count_.fetch_add(1, std::memory_order_acq_rel);
        break;
      case EdgeWait::timed_out: return {exec::WaitStatus::timed_out, c};
      case EdgeWait::error:
        errors_.fetch_add(1, std::memory_order_relaxed);
        return {exec::WaitStatus::timed_out, c};
    }
  }
}

// --- GpioSet ---

Result<GpioSet> GpioSet::open(const GpioConfig& cfg, std::shared_ptr<GpioBackend> gpio) {
  GpioSet s;
  if (cfg.obstacle_alarm) {
    auto a = ObstacleAlarm::create(gpio, *cfg.obstacle_alarm);
    if (!a) return Unexpected<Error>{a.error()};
    s.alarm = std::move(*a);
  }
  for (const auto& [task, line] : cfg.activity) {
    auto p = ActivityPin::create(gpio, line, task);
    if (!p) return Unexpected<Error>{p.error()};
    s.activity.emplace(task, std::move(*p));
  }
  for (const auto& [cam, t] : cfg.frame_trigger) {
    auto tr = FrameTrigger::create(gpio, t, cam);
    if (!tr) return Unexpected<Error>{tr.error()};
    s.triggers.emplace(cam, std::move(*tr));
  }
  return s;
}

}  // namespace reflex::hw
