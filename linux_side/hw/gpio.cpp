// Obstacle alarm, activity pins, frame trigger and the `gpio:` config section.
#include "linux_side/hw/gpio.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>

namespace reflex::hw {
namespace {

std::string where(const YAML::Node& n, const std::string& file, const std::string& key) {
  const auto m = n.Mark();
  return file + ":" + std::to_string(m.line + 1) + ": " + key;
}

Result<LineSpec> parse_line(const YAML::Node& n, const std::string& file, const std::string& key,
                            const std::string& default_chip) {
  if (!n.IsMap()) return fail(Errc::parse, where(n, file, key) + ": expected {chip: ..., line: N}");
  LineSpec s;
  try {
    s.chip = n["chip"] ? n["chip"].as<std::string>() : default_chip;
    if (s.chip.empty()) return fail(Errc::parse, where(n, file, key + ".chip") + ": missing (and no gpio.chip default)");
    if (!n["line"]) return fail(Errc::parse, where(n, file, key + ".line") + ": missing (the line offset on the chip)");
    const long v = n["line"].as<long>();
    if (v < 0 || v > 1023) return fail(Errc::parse, where(n["line"], file, key + ".line") + ": " + std::to_string(v) + " out of range 0..1023");
    s.line = static_cast<unsigned>(v);
    s.active_low = n["active_low"] ? n["active_low"].as<bool>() : false;
  } catch (const YAML::Exception& e) {
    return fail(Errc::parse, where(n, file, key) + ": " + e.msg);
  }
  return s;
}

}  // namespace

Result<GpioConfig> parse_gpio_config(const YAML::Node& g, const std::string& file) {
  GpioConfig cfg;
  if (!g || g.IsNull()) return cfg;
  if (!g.IsMap()) return fail(Errc::parse, where(g, file, "gpio") + ": expected a map");
  for (const auto& kv : g) {
    const auto k = kv.first.as<std::string>();
    if (k != "chip" && k != "obstacle_alarm" && k != "activity" && k != "frame_trigger")
      return fail(Errc::parse, where(kv.first, file, "gpio." + k) + ": unknown key (chip, obstacle_alarm, activity, frame_trigger)");
  }
  const std::string chip = g["chip"] ? g["chip"].as<std::string>() : "";
  try {
    if (const auto a = g["obstacle_alarm"]) {
      auto l = parse_line(a, file, "gpio.obstacle_alarm", chip);
      if (!l) return Unexpected<Error>{l.error()};
      GpioConfig::Alarm al;
      al.line = *l;
      if (a["distance_m"]) al.distance_m = a["distance_m"].as<float>();
      al.release_m = a["release_m"] ? a["release_m"].as<float>() : al.distance_m * 1.1f;
      if (!(al.distance_m > 0.f))
        return fail(Errc::parse, where(a, file, "gpio.obstacle_alarm.distance_m") + ": must be > 0 (metres)");
      if (al.release_m < al.distance_m)
        return fail(Errc::parse, where(a, file, "gpio.obstacle_alarm.release_m") + ": must be >= distance_m");
      cfg.obstacle_alarm = al;
    }
    if (const auto act = g["activity"]) {
      if (!act.IsMap()) return fail(Errc::parse, where(act, file, "gpio.activity") + ": expected task: {chip, line}");
      for (const auto& kv : act) {
        const auto task = kv.first.as<std::string>();
        auto l = parse_line(kv.second, file, "gpio.activity." + task, chip);
        if (!l) return Unexpected<Error>{l.error()};
        cfg.activity[task] = *l;
      }
    }
    if (const auto tr = g["frame_trigger"]) {
      if (!tr.IsMap()) return fail(Errc::parse, where(tr, file, "gpio.frame_trigger") + ": expected camera: {chip, line, edge}");
      for (const auto& kv : tr) {
        const auto cam = kv.first.as<std::string>();
        auto l = parse_line(kv.second, file, "gpio.frame_trigger." + cam, chip);
        if (!l) return Unexpected<Error>{l.error()};
        GpioConfig::Trigger t;
        t.line = *l;
        const auto e = kv.second["edge"] ? kv.second["edge"].as<std::string>() : "rising";
        if (e == "rising") t.edge = Edge::rising;
        else if (e == "falling") t.edge = Edge::falling;
        else if (e == "both") t.edge = Edge::both;
        else return fail(Errc::parse, where(kv.second["edge"], file, "gpio.frame_trigger." + cam + ".edge") + ": '" + e + "' is not rising, falling or both");
        cfg.frame_trigger[cam] = t;
      }
    }
  } catch (const YAML::Exception& e) {
    return fail(Errc::parse, file + ":" + std::to_string(e.mark.line + 1) + ": gpio: " + e.msg);
  }
  // One line, one role: two roles on the same pin would fight over it.
  std::map<std::pair<std::string, unsigned>, std::string> used;
  auto claim = [&](const LineSpec& s, const std::string& role) -> Result<void> {
    auto [it, fresh] = used.emplace(std::make_pair(s.chip, s.line), role);
    if (!fresh) return fail(Errc::parse, file + ": gpio." + role + ": line " + s.chip + ":" + std::to_string(s.line) + " is already gpio." + it->second);
    return {};
  };
  if (cfg.obstacle_alarm)
    if (auto r = claim(cfg.obstacle_alarm->line, "obstacle_alarm"); !r) return Unexpected<Error>{r.error()};
  for (const auto& [t, s] : cfg.activity)
    if (auto r = claim(s, "activity." + t); !r) return Unexpected<Error>{r.error()};
  for (const auto& [c, t] : cfg.frame_trigger)
    if (auto r = claim(t.line, "frame_trigger." + c); !r) return Unexpected<Error>{r.error()};
  return cfg;
}

Result<GpioConfig> load_gpio_config(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    return fail(Errc::not_found, file + ": cannot read");
  } catch (const YAML::Exception& e) {
    return fail(Errc::parse, file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return parse_gpio_config(root["gpio"], file);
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
