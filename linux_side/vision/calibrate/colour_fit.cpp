// Colour class fitting from samples: percentiles, circular hue arcs, overlap splitting.
#include "linux_side/vision/calibrate/colour_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "linux_side/vision/stats.hpp"

namespace reflex::vision::calibrate {
namespace {

// Trimmed interval of a sample set.
struct Interval {
  double lo = 0, hi = 0;
};
Interval trimmed(std::vector<double> v, double trim) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  const auto n = v.size();
  const auto k = static_cast<std::size_t>(std::floor(trim * static_cast<double>(n)));
  return Interval{v[std::min(k, n - 1)], v[n - 1 - std::min(k, n - 1)]};
}

// A hue arc: from `start` (degrees, [0, 360)) counter-clockwise over `span` degrees.
struct Arc {
  double start = 0, span = 360;
  double end() const { return std::fmod(start + span, 360.0); }
};
// The arc holding the phases with the largest empty gap left out, trimmed.
Arc hue_arc(std::vector<double> p, double trim) {
  if (p.empty()) return {};
  std::sort(p.begin(), p.end());
  double gap = 360.0 - (p.back() - p.front()), start = p.front();
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i] - p[i - 1] > gap) gap = p[i] - p[i - 1], start = p[i];
  std::vector<double> rel;
  rel.reserve(p.size());
  for (double x : p) rel.push_back(std::fmod(x - start + 360.0, 360.0));
  const Interval t = trimmed(rel, trim);
  return Arc{std::fmod(start + t.lo, 360.0), t.hi - t.lo};
}

struct Stats {
  ColourClass cls;
  std::size_t n = 0;
  bool achromatic = false;
  Interval y, m;
  Arc p;
};

Stats stats_of(const ClassSamples& s, const FitOptions& o) {
  Stats st{s.cls};
  st.n = s.yuv.size();
  std::vector<double> ys, ms, ps;
  for (const auto& c : s.yuv) {
    const Ymp q = to_ymp(c.y, c.u, c.v);
    ys.push_back(q.y), ms.push_back(q.m), ps.push_back(q.p);
  }
  const double mm = median(ms);
  st.achromatic = mm < o.achromatic_m;
  if (st.achromatic) {
    st.y = trimmed(ys, o.trim);
    st.m = Interval{0, trimmed(ms, o.trim).hi};
    return st;
  }
  // Near-grey pixels of a coloured class (logos, highlights, seams on a ball) have no meaningful
  // hue and would drag M to 0: the box is fitted on the coloured ones.
  // Their partial blends (a highlight's rim) keep some colour but drift towards the white point's
  // hue: the class's hue is taken from its core (trimmed harder), and Y and M from the samples in it.
  const double floor_m = std::max(0.5 * o.achromatic_m, 0.45 * mm);
  std::vector<double> p2;
  for (std::size_t i = 0; i < ms.size(); ++i)
    if (ms[i] >= floor_m) p2.push_back(ps[i]);
  st.p = hue_arc(p2, std::max(o.trim, 0.04));
  std::vector<double> y2, m2;
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const double rel = std::fmod(ps[i] - st.p.start + 360.0, 360.0);
    if (ms[i] >= floor_m && rel <= st.p.span) y2.push_back(ys[i]), m2.push_back(ms[i]);
  }
  st.y = trimmed(y2, o.trim);
  st.m = trimmed(m2, o.trim);
  return st;
}

YmpRange box_of(const Stats& s, const FitOptions& o) {
  YmpRange r;
  const double my = std::max(o.min_margin_y, o.margin * (s.y.hi - s.y.lo));
  const double mm = std::max(o.min_margin_m, o.margin * (s.m.hi - s.m.lo));
  r.y_min = std::clamp(std::floor(s.y.lo - my), 0.0, 255.0);
  r.y_max = std::clamp(std::ceil(s.y.hi + my), 0.0, 255.0);
  r.m_min = s.achromatic ? 0.0 : std::clamp(std::floor(s.m.lo - mm), 0.0, 182.0);
  r.m_max = std::clamp(std::ceil(s.m.hi + mm), 0.0, 182.0);
  // A box that reaches down to near grey (a white line under a slight colour cast) cannot keep a
  // hue there: at M of a few levels the phase is noise, and without the cast the same line is
  // grey. Such a class gets every phase from M 0 up.
  if (s.achromatic || r.m_min <= 0.5 * o.achromatic_m) {
    r.m_min = 0, r.p_from = 0, r.p_to = 360;
    return r;
  }
  const double mp = std::max(o.min_margin_p, o.margin * s.p.span);
  if (s.p.span + 2 * mp >= 360) {
    r.p_from = 0, r.p_to = 360;
    return r;
  }
  r.p_from = std::round(std::fmod(s.p.start - mp + 720.0, 360.0));
  r.p_to = std::round(std::fmod(s.p.start + s.p.span + mp, 360.0));
  return r;
}

// M and P of every (U, V), once.
struct MpTable {
  std::vector<float> m, p;
  MpTable() : m(65536), p(65536) {
    for (int u = 0; u < 256; ++u)
      for (int v = 0; v < 256; ++v) {
        const Ymp q = to_ymp(0, static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(v));
        m[static_cast<std::size_t>(u * 256 + v)] = static_cast<float>(q.m);
        p[static_cast<std::size_t>(u * 256 + v)] = static_cast<float>(q.p);
      }
  }
};

bool overlap(const YmpRange& a, const YmpRange& b, const MpTable& t) {
  if (a.y_max < b.y_min || b.y_max < a.y_min) return false;
  for (std::size_t i = 0; i < t.m.size(); ++i)
    if (a.contains_mp(t.m[i], t.p[i]) && b.contains_mp(t.m[i], t.p[i])) return true;
  return false;
}

// Separate a and b along one dimension where their samples leave a gap: the best of Y, M, P.
bool split(const Stats& sa, YmpRange& a, const Stats& sb, YmpRange& b, std::string& how) {
  struct Cand {
    double score = -1;
    int dim = -1;  // 0 Y, 1 M, 2 P
    double mid = 0, mid2 = 0;
    bool a_low = true;
  } best;
  auto linear = [&](int dim, Interval ia, Interval ib) {
    const double g1 = ib.lo - ia.hi, g2 = ia.lo - ib.hi;  // a below b / b below a
    const double span = (ia.hi - ia.lo) + (ib.hi - ib.lo) + 1;
    const double g = std::max(g1, g2);
    if (g > 0 && g / span > best.score) best = Cand{g / span, dim, g1 > 0 ? (ia.hi + ib.lo) / 2 : (ib.hi + ia.lo) / 2, 0, g1 > 0};
  };
  linear(0, sa.y, sb.y);
  // M: an achromatic class's lower bound is 0 by construction; its upper sample bound counts.
  linear(1, sa.m, sb.m);
  if (!sa.achromatic && !sb.achromatic) {
    // Arcs a = [a0, a0 + as], b = [b0, b0 + bs]: disjoint when b starts after a ends and ends
    // before a starts again; the gaps are a.end -> b.start and b.end -> a.start.
    const double g1 = std::fmod(sb.p.start - sa.p.end() + 720.0, 360.0), g2 = std::fmod(sa.p.start - sb.p.end() + 720.0, 360.0);
    if (g1 + g2 + sa.p.span + sb.p.span <= 360.5) {
      const double span = sa.p.span + sb.p.span + 1, g = std::min(g1, g2);
      if (g / span > best.score)
        best = Cand{g / span, 2, std::fmod(sa.p.end() + g1 / 2, 360.0), std::fmod(sb.p.end() + g2 / 2, 360.0), true};
    }
  }
  if (best.dim < 0) return false;
  char b2[96];
  if (best.dim == 2) {
    // a runs from mid2 to mid, b from mid to mid2 (each keeps its side of both gaps).
    a.p_from = std::ceil(best.mid2 + 0.5), a.p_to = std::floor(best.mid - 0.5);
    b.p_from = std::ceil(best.mid + 0.5), b.p_to = std::floor(best.mid2 - 0.5);
    for (auto* v : {&a.p_from, &a.p_to, &b.p_from, &b.p_to}) *v = std::fmod(*v + 360.0, 360.0);
    std::snprintf(b2, sizeof b2, "split at P = %.0f and %.0f deg", best.mid, best.mid2);
  } else {
    double& a_edge = best.dim == 0 ? (best.a_low ? a.y_max : a.y_min) : (best.a_low ? a.m_max : a.m_min);
    double& b_edge = best.dim == 0 ? (best.a_low ? b.y_min : b.y_max) : (best.a_low ? b.m_min : b.m_max);
    a_edge = best.a_low ? std::floor(best.mid - 0.5) : std::ceil(best.mid + 0.5);
    b_edge = best.a_low ? std::ceil(best.mid + 0.5) : std::floor(best.mid - 0.5);
    std::snprintf(b2, sizeof b2, "split at %s = %.1f", best.dim == 0 ? "Y" : "M", best.mid);
  }
  how = b2;
  return true;
}


// Leave the none samples out of a box: move one edge at a time (Y, M or a hue end) to where it
// drops the most none samples for the fewest of the class's own, within a loss budget.
struct Ymp3 {
  double y, m, p;
};
bool inside(const YmpRange& r, const Ymp3& q) { return r.contains_y(q.y) && r.contains_mp(q.m, q.p); }

void tighten(YmpRange& box, const std::vector<Ymp3>& pos, const std::vector<Ymp3>& neg, double max_loss) {
  if (neg.empty() || pos.empty()) return;
  const auto count = [](const YmpRange& r, const std::vector<Ymp3>& v) {
    std::size_t n = 0;
    for (const auto& q : v) n += inside(r, q) ? 1 : 0;
    return n;
  };
  const double pos0 = static_cast<double>(count(box, pos));
  for (int iter = 0; iter < 4; ++iter) {
    const std::size_t neg_in = count(box, neg);
    if (static_cast<double>(neg_in) <= 0.001 * static_cast<double>(neg.size())) return;
    YmpRange best = box;
    double best_gain = 0;
    // Candidate edges: each at a few quantiles of the none samples still inside.
    std::vector<double> ys, ms;
    for (const auto& q : neg)
      if (inside(box, q)) ys.push_back(q.y), ms.push_back(q.m);
    std::sort(ys.begin(), ys.end());
    std::sort(ms.begin(), ms.end());
    auto try_box = [&](const YmpRange& r) {
      const double lost = pos0 - static_cast<double>(count(r, pos));
      if (lost > max_loss * pos0) return;
      const double removed = static_cast<double>(neg_in) - static_cast<double>(count(r, neg));
      const double gain = removed / static_cast<double>(neg.size()) - 2.0 * lost / pos0;
      if (gain > best_gain) best_gain = gain, best = r;
    };
    for (double qf : {0.1, 0.25, 0.5, 0.75, 0.9, 0.99}) {
      const auto k = static_cast<std::size_t>(qf * static_cast<double>(ys.size() - 1));
      YmpRange r = box;
      r.y_min = std::ceil(ys[k] + 0.5);
      if (r.y_min <= r.y_max) try_box(r);
      r = box;
      r.y_max = std::floor(ys[ys.size() - 1 - k] - 0.5);
      if (r.y_min <= r.y_max) try_box(r);
      r = box;
      r.m_min = std::ceil(ms[k] + 0.5);
      if (r.m_min <= r.m_max) try_box(r);
      r = box;
      r.m_max = std::floor(ms[ms.size() - 1 - k] - 0.5);
      if (r.m_min <= r.m_max) try_box(r);
    }
    if (best_gain <= 0) return;
    box = best;
  }
}
}  // namespace

void measure(const ColourConfig& cfg, const std::vector<ClassSamples>& samples, std::vector<ClassFit>& fit) {
  const ColourTable t = compile(cfg, cfg.range);
  for (auto& f : fit) {
    f.own = f.none = 0;
    f.other.fill(0);
    const ClassSamples* s = nullptr;
    for (const auto& c : samples)
      if (!c.none && c.cls == f.cls) s = &c;
    if (!s || s->yuv.empty()) continue;
    std::size_t own = 0, none = 0;
    std::array<std::size_t, kColourClassCount> other{};
    for (const auto& c : s->yuv) {
      const ClassMask m = t.classify(c.y, c.u, c.v);
      if (m & bit(f.cls)) ++own;
      if (!m) ++none;
      for (int k = 0; k < kColourClassCount; ++k)
        if (k != static_cast<int>(f.cls) && ((m >> k) & 1u)) ++other[static_cast<std::size_t>(k)];
    }
    const double n = static_cast<double>(s->yuv.size());
    f.own = static_cast<double>(own) / n;
    f.none = static_cast<double>(none) / n;
    for (int k = 0; k < kColourClassCount; ++k) f.other[static_cast<std::size_t>(k)] = static_cast<double>(other[static_cast<std::size_t>(k)]) / n;
  }
}

namespace {

// The samples per class (the ball's merged into the ball class: a yellow ball, the yellow
// class) and the "none" samples, in YMP.
void merge_samples(const std::vector<ClassSamples>& in, const FitOptions& o, std::vector<ClassSamples>& samples,
                   std::vector<Ymp3>& none) {
  for (const auto& s : in) {
    if (s.none) {
      for (const auto& c : s.yuv) {
        const Ymp q = to_ymp(c.y, c.u, c.v);
        none.push_back(Ymp3{q.y, q.m, q.p});
      }
      continue;
    }
    const ColourClass c = s.cls == ColourClass::ball ? o.ball_class : s.cls;
    auto it = std::find_if(samples.begin(), samples.end(), [c](const ClassSamples& x) { return x.cls == c; });
    if (it == samples.end()) {
      samples.push_back(ClassSamples{c, s.yuv});
    } else {
      it->yuv.insert(it->yuv.end(), s.yuv.begin(), s.yuv.end());
    }
  }
}

// One class's box from its statistics, tightened against the "none" samples.
ClassFit fit_class(const ClassSamples& s, const Stats& st, const FitOptions& o, const std::vector<Ymp3>& none) {
  ClassFit f;
  f.cls = s.cls;
  f.samples = s.yuv.size();
  f.fitted = true;
  f.achromatic = st.achromatic;
  f.range = box_of(st, o);
  if (!none.empty()) {
    std::vector<Ymp3> pos;
    pos.reserve(s.yuv.size());
    for (const auto& c : s.yuv) {
      const Ymp q = to_ymp(c.y, c.u, c.v);
      pos.push_back(Ymp3{q.y, q.m, q.p});
    }
    tighten(f.range, pos, none, o.max_loss_to_none);
    std::size_t in_box = 0;
    for (const auto& q : none) in_box += inside(f.range, q) ? 1 : 0;
    f.none_inside = static_cast<double>(in_box) / static_cast<double>(none.size());
  }
  return f;
}

// Classes without patches are kept from the base colours as written.
void keep_base_classes(const ColourConfig& base, const FitOptions& o, FitResult& r) {
  if (base.range != o.range)
    r.warnings.push_back("base colours are in " + std::string(capture::to_string(base.range)) + " range, the fit in " +
                         std::string(capture::to_string(o.range)) + ": its unpainted classes are kept as written");
  for (const auto& c : base.classes) {
    const ColourClass cls = c.cls;
    if (std::any_of(r.classes.begin(), r.classes.end(), [cls](const ClassFit& f) { return f.cls == cls; })) continue;
    if (cls == ColourClass::ball && o.ball_class != ColourClass::ball) continue;  // the ball is the other class now
    ClassFit f;
    f.cls = cls;
    f.range = c.range;
    r.classes.push_back(f);
  }
}

// Overlapping pairs: split where the samples separate, else noted (declared later).
void resolve_overlaps(FitResult& r, const std::vector<Stats>& stats, const FitOptions& o) {
  const MpTable mp;
  for (std::size_t i = 0; i < r.classes.size(); ++i)
    for (std::size_t j = i + 1; j < r.classes.size(); ++j) {
      auto& a = r.classes[i];
      auto& b = r.classes[j];
      if (!overlap(a.range, b.range, mp)) continue;
      OverlapNote note{a.cls, b.cls, false, ""};
      const Stats* sa = nullptr;
      const Stats* sb = nullptr;
      for (const auto& s : stats) {
        if (s.cls == a.cls) sa = &s;
        if (s.cls == b.cls) sb = &s;
      }
      if (o.resolve_overlaps && sa && sb) {
        YmpRange ra = a.range, rb = b.range;
        if (split(*sa, ra, *sb, rb, note.how) && !overlap(ra, rb, mp)) {
          a.range = ra, b.range = rb;
          note.resolved = true;
        }
      }
      r.overlaps.push_back(note);
    }
}

// The unresolved overlaps, declared in the config (that pair may overlap; every other pair is
// still checked), measured and warned about.
void declare_overlaps(FitResult& r, const std::vector<ClassSamples>& samples) {
  for (const auto& f : r.classes) r.config.classes.push_back(ColourClassConfig{f.cls, f.range, 0, 0});
  for (auto& n : r.overlaps) {
    if (n.resolved) continue;
    for (auto& c : r.config.classes)
      if (c.cls == n.a) c.may_overlap = static_cast<ClassMask>(c.may_overlap | bit(n.b));
  }
  measure(r.config, samples, r.classes);
  for (auto& n : r.overlaps) {
    if (n.resolved) continue;
    double share = 0;
    for (const auto& f : r.classes)
      if (f.cls == n.a) share = f.other[static_cast<std::size_t>(n.b)];
    char b[200];
    std::snprintf(b, sizeof b, "declared: %.1f%% of %s's samples also classify as %s", 100 * share,
                  std::string(to_string(n.a)).c_str(), std::string(to_string(n.b)).c_str());
    n.how = b;
    r.warnings.push_back(std::string(to_string(n.a)) + " and " + std::string(to_string(n.b)) +
                         " overlap and their samples do not separate in Y, M or P: " + n.how +
                         " (paint cleaner patches, or check the light)");
  }
}

// Warnings about fitted classes that hold "none" colours or miss their own samples.
void quality_warnings(FitResult& r) {
  for (const auto& f : r.classes) {
    if (!f.fitted) continue;
    const std::string n(to_string(f.cls));
    if (f.none_inside > 0.005) {
      char b[200];
      std::snprintf(b, sizeof b, "%s: %.1f%% of the none samples still classify as %s (they share its colours)", n.c_str(),
                    100 * f.none_inside, n.c_str());
      r.warnings.push_back(b);
    }
    if (f.own < 0.9) {
      char b[200];
      std::snprintf(b, sizeof b, "%s: only %.1f%% of its samples classify as %s (%.1f%% as nothing): the patches hold other colours, or the light varies more than the margin",
                    n.c_str(), 100 * f.own, n.c_str(), 100 * f.none);
      r.warnings.push_back(b);
    }
  }
}

}  // namespace

Result<FitResult> fit_colours(const std::vector<ClassSamples>& in, const FitOptions& o, const ColourConfig* base) {
  std::vector<ClassSamples> samples;
  std::vector<Ymp3> none;
  merge_samples(in, o, samples, none);
  FitResult r;
  r.config.range = o.range;
  r.config.ball_class = o.ball_class;
  r.config.source = "<fitted>";
  std::vector<Stats> stats;
  for (const auto& s : samples) {
    if (s.yuv.empty()) continue;
    if (s.yuv.size() < 50)
      r.warnings.push_back(std::string(to_string(s.cls)) + ": only " + std::to_string(s.yuv.size()) +
                           " samples: paint more of it (several frames, lit and shadowed parts)");
    stats.push_back(stats_of(s, o));
    r.classes.push_back(fit_class(s, stats.back(), o, none));
  }
  if (base) keep_base_classes(*base, o, r);
  if (r.classes.empty()) return fail(Errc::invalid_argument, "no samples for any class (the patches mark nothing?)");
  resolve_overlaps(r, stats, o);
  declare_overlaps(r, samples);
  quality_warnings(r);
  if (auto v = validate(r.config); !v) return Unexpected<Error>{v.error()};
  return r;
}

std::string fit_table(const FitResult& r) {
  std::string s = "class     samples   Y         M         P (deg)     own%  none%  other\n";
  char b[200];
  for (const auto& f : r.classes) {
    std::string other;
    for (int k = 0; k < kColourClassCount; ++k)
      if (f.other[static_cast<std::size_t>(k)] >= 0.005) {
        char c[48];
        std::snprintf(c, sizeof c, "%s%s %.1f%%", other.empty() ? "" : ", ", std::string(kColourClassNames[static_cast<std::size_t>(k)]).c_str(),
                      100 * f.other[static_cast<std::size_t>(k)]);
        other += c;
      }
    if (f.none_inside >= 0.0005) {
      char c[48];
      std::snprintf(c, sizeof c, "%snone-patches %.1f%%", other.empty() ? "" : ", ", 100 * f.none_inside);
      other += c;
    }
    if (f.fitted) {
      std::snprintf(b, sizeof b, "%-9s %7zu   %3.0f-%-3.0f   %3.0f-%-3.0f   %3.0f-%-3.0f  %6.1f %6.1f  %s\n", std::string(to_string(f.cls)).c_str(),
                    f.samples, f.range.y_min, f.range.y_max, f.range.m_min, f.range.m_max, f.range.p_from, f.range.p_to, 100 * f.own,
                    100 * f.none, other.c_str());
    } else {
      std::snprintf(b, sizeof b, "%-9s    kept   %3.0f-%-3.0f   %3.0f-%-3.0f   %3.0f-%-3.0f  (no samples: from the base file)\n",
                    std::string(to_string(f.cls)).c_str(), f.range.y_min, f.range.y_max, f.range.m_min, f.range.m_max, f.range.p_from,
                    f.range.p_to);
    }
    s += b;
  }
  for (const auto& n : r.overlaps) {
    std::snprintf(b, sizeof b, "overlap %s / %s: %s\n", std::string(to_string(n.a)).c_str(), std::string(to_string(n.b)).c_str(),
                  n.how.c_str());
    s += b;
  }
  for (const auto& w : r.warnings) s += "warning: " + w + "\n";
  return s;
}

}  // namespace reflex::vision::calibrate
