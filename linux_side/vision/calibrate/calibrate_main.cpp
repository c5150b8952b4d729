// reflex-calibrate: the colour calibration a team makes at the field before a game. Frames come
// from a camera of the robot config (its V4L2 device, recording, video or the synthetic field) or
// from a recording / video / device given here; patches are painted in a window (where a display
// exists) or read from a patches file (headless). Each class is fitted in YMP from its samples with
// a margin; the tool prints the fit, the overlaps it split or declared, white-balance / exposure
// advice in the camera's V4L2 controls, writes colours.yaml (--out, e.g. config/cameras/front.colours.yaml
// for one camera), the classified frames and histograms (--report DIR), and from an empty-field
// recording the camera's self mask (--mask-out).
//   reflex-calibrate --camera front --recording rec/ --patches front.patches.yaml --out front.colours.yaml
//   reflex-calibrate --camera front --sim --seed 3 --patches p.yaml --classes yellow blue   (refit two classes)
//   reflex-calibrate --camera omni --recording empty/ --colours config/colours.yaml --mask-out omni.mask.png
//   reflex-calibrate --camera front --device /dev/video0          (window: paint, f fit, s save)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>

#include "linux_side/capture/v4l2_source.hpp"
#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/sources.hpp"
#include "linux_side/sim/config.hpp"
#include "linux_side/vision/calibrate/guidance.hpp"
#include "linux_side/vision/calibrate/self_mask.hpp"
#include "linux_side/vision/calibrate/session.hpp"
#include "linux_side/vision/camera_assets.hpp"
#include "linux_side/vision/camera_vision.hpp"
#include "linux_side/vision/debug_view.hpp"
#include "linux_side/vision/obstacle_scan.hpp"
#include "linux_side/vision/tracker_registry.hpp"

using namespace reflex;
using namespace reflex::vision;
using namespace reflex::vision::calibrate;

namespace {

struct Args {
  std::string config = "config/robot.yaml", camera = "front";
  std::vector<std::string> recordings, sim_configs;  // several: one pass each, samples pooled
  std::string video, device;
  bool sim = false;
  long long seed = -1;
  std::string patches, patches_out, out, colours, report, mask_out;
  std::string range = "studio", source_range, ball_class = "ball";
  std::vector<std::string> classes;  // fit only these (empty: every class with patches)
  double margin = 0.15, trim = 0.01, mask_share = 0.9, mask_max_distance = -1;
  int frames = 0;
  bool window = false, headless = false, json = false;
};

int die(const std::string& m) {
  std::fprintf(stderr, "reflex-calibrate: %s\n", m.c_str());
  return 1;
}

int passes(const Args& a) { return static_cast<int>(std::max<std::size_t>({1, a.recordings.size(), a.sim_configs.size()})); }

// The camera as the robot config describes it, with the source the command line asks for (in
// pass `pass` of several recordings / synthetic configs).
Result<pipeline::RobotConfig> camera_config(const Args& a, int pass = 0) {
  auto cfg = pipeline::load_config(a.config);
  if (!cfg) return Unexpected<Error>{cfg.error()};
  const int ci = cfg->camera_index(a.camera);
  if (ci < 0) return fail(Errc::not_found, a.config + ": no camera '" + a.camera + "'");
  auto& c = cfg->cameras[static_cast<std::size_t>(ci)];
  c.loop = false;
  const auto k = static_cast<std::size_t>(pass);
  if (!a.recordings.empty()) c.source = pipeline::SourceKind::raw, c.source_path = a.recordings[std::min(k, a.recordings.size() - 1)];
  if (!a.video.empty()) c.source = pipeline::SourceKind::video, c.source_path = a.video;
  if (!a.device.empty()) c.source = pipeline::SourceKind::v4l2, c.source_path = a.device;
  if (a.sim) c.source = pipeline::SourceKind::synthetic;
  if (!a.sim_configs.empty()) cfg->sim.config = a.sim_configs[std::min(k, a.sim_configs.size() - 1)];
  if (a.seed >= 0) cfg->sim.seed = static_cast<std::uint64_t>(a.seed);
  return cfg;
}

// What range the frames come in: as given, else what the source is known to deliver.
capture::ColourRange source_range(const Args& a, const pipeline::RobotConfig& cfg, const pipeline::CameraConfig& cam,
                                  const CameraVision& cv) {
  if (!a.source_range.empty()) return *capture::colour_range_from_name(a.source_range);
  if (cam.source == pipeline::SourceKind::synthetic) {
    if (auto s = sim::load_sim(cfg.sim.config)) return s->effects.colour_range;
  }
  if (cam.source == pipeline::SourceKind::video) return capture::ColourRange::studio;  // the video source converts to studio
  return cv.range;  // camera and recordings: what the camera file declares
}

// Streams frames; a truncated recording (short read) is its end, said once.
class Frames {
 public:
  static Result<Frames> open(const pipeline::RobotConfig& cfg, int camera) {
    auto s = pipeline::make_source(cfg, camera);
    if (!s) return Unexpected<Error>{s.error()};
    if (auto r = (*s)->start(); !r) return Unexpected<Error>{r.error()};
    Frames f;
    f.src_ = std::move(*s);
    f.buf_.resize(f.src_->format().bytes());
    return f;
  }
  // False at the end.
  bool next(ImageView& v) {
    auto m = src_->next(buf_, std::chrono::seconds(2));
    if (!m) {
      if (m.error().code == Errc::timed_out && ++timeouts_ < 5) return next(v);
      if (m.error().code == Errc::io) note_ = "recording ends early (" + m.error().message + "): treated as its end after " +
                                              std::to_string(n_) + " frames";
      else if (m.error().code != Errc::not_found) note_ = m.error().message;
      return false;
    }
    const auto f = src_->format();
    v = ImageView{buf_.data(), buf_.size(), f.width, f.height, 2 * f.width, PixelFormat::yuyv};
    ++n_;
    return true;
  }
  capture::FrameSource& source() { return *src_; }
  const std::string& note() const { return note_; }

 private:
  std::unique_ptr<capture::FrameSource> src_;
  std::vector<std::uint8_t> buf_;
  std::string note_;
  int n_ = 0, timeouts_ = 0;
};

// Current values of the V4L2 controls: read back from a live camera, else as configured.
std::map<std::string, int> controls_of(Frames& fr, const pipeline::CameraConfig& cam) {
  std::map<std::string, int> cur;
  for (const auto& c : cam.controls) cur[c.name] = c.value;
  if (auto* v = dynamic_cast<capture::V4l2Source*>(&fr.source()))
    for (const auto& r : v->controls())
      if (r.applied) cur[r.name] = r.readback;
  return cur;
}

// The camera's obstacle scan on a frame: sectors hit (for the self-mask check).
int sectors_hit(const Tracker& scan_tracker, const ImageView& v) {
  auto& scan = const_cast<ObstacleScan&>(static_cast<const ObstacleScan&>(scan_tracker));
  ObstacleScanResult out;
  ObjectResult sum;
  if (scan.scan(v, {}, out, sum) != TrackError::ok) return -1;
  int n = 0;
  for (int i = 0; i < out.n_sectors; ++i) n += out.sectors[static_cast<std::size_t>(i)].found ? 1 : 0;
  return n;
}

int run_mask(const Args& a, const pipeline::RobotConfig& cfg, int ci, const CameraAssets& cam, const ColourConfig& colours,
             capture::ColourRange frames_range, nlohmann::json& js) {
  const auto& cc = cfg.cameras[static_cast<std::size_t>(ci)];
  const ColourTable table = compile(colours, frames_range);
  SelfMaskOptions mo;
  mo.min_share = a.mask_share;
  // Our own robot is near: a perspective camera's mask stops at 1.5 m (the far hall floor, often
  // not carpet, is no part of us); an omni camera's mirror supports cross the whole image.
  mo.max_distance_m = a.mask_max_distance >= 0 ? a.mask_max_distance
                      : cam.ground && cam.ground->kind() == geometry::CameraKind::perspective ? 1.5 : 0.0;
  SelfMaskBuilder b(cc.width, cc.height, table, cam.ground.get(), mo);
  auto fr = Frames::open(cfg, ci);
  if (!fr) return die(fr.error().message);
  std::vector<std::vector<std::uint8_t>> kept;  // for the before/after scan check
  ImageView v;
  const int limit = a.frames > 0 ? a.frames : 200;
  while (b.frames() < limit && fr->next(v)) {
    b.add(v);
    if (kept.size() < 50) kept.emplace_back(v.data, v.data + v.size_bytes);
  }
  if (!fr->note().empty()) std::fprintf(stderr, "reflex-calibrate: %s\n", fr->note().c_str());
  if (b.frames() < 10) return die("the self mask needs at least 10 frames of an empty field (got " + std::to_string(b.frames()) + ")");
  const auto mask = b.mask();
  if (auto r = save_self_mask(mask, cc.width, cc.height, a.mask_out); !r) return die(r.error().message);
  // The scan with and without it, on the same frames.
  TrackerSetup s{cc.width, cc.height, &table, cam.ground.get(), cam.vision.has_scan ? &cam.vision.scan : nullptr, {}};
  const std::string kind = cc.name == "omni" ? "obstacles_omni" : "obstacles_front";
  auto without = make_tracker(kind, s);
  s.self_mask = mask;
  auto with = make_tracker(kind, s);
  if (!without || !with) return die("obstacle scan: " + (without ? with.error().message : without.error().message));
  double hits_without = 0, hits_with = 0;
  long frames_with_hits = 0;
  for (const auto& f : kept) {
    const ImageView fv{f.data(), f.size(), cc.width, cc.height, 2 * cc.width, PixelFormat::yuyv};
    hits_without += sectors_hit(**without, fv);
    const int h = sectors_hit(**with, fv);
    hits_with += h;
    frames_with_hits += h > 0 ? 1 : 0;
  }
  const double n = static_cast<double>(kept.size());
  js["self_mask"] = {{"file", a.mask_out}, {"frames", b.frames()}, {"coverage", SelfMaskBuilder::coverage(mask)},
                     {"sectors_hit_per_frame_without", hits_without / n}, {"sectors_hit_per_frame_with", hits_with / n},
                     {"frames_with_hits_with_mask", frames_with_hits}, {"frames_checked", kept.size()}};
  if (!a.json) {
    std::printf("self mask %s: %d frames, %.1f%% of the image is our own robot\n", a.mask_out.c_str(), b.frames(),
                100 * SelfMaskBuilder::coverage(mask));
    std::printf("  obstacle scan on %zu of those frames: %.1f sectors hit per frame without the mask, %.1f with it (%ld frames with a hit)\n",
                kept.size(), hits_without / n, hits_with / n, frames_with_hits);
    std::printf("  use it: add  self_mask: %s  to %s\n", std::filesystem::path(a.mask_out).filename().c_str(), cam.vision.file.c_str());
  }
  return 0;
}

// The command line.
void add_options(CLI::App& app, Args& a) {
  app.add_option("-c,--config", a.config, "robot config (cameras, colours)")->capture_default_str();
  app.add_option("--camera", a.camera, "camera of the robot config")->capture_default_str();
  app.add_option("--recording", a.recordings, "raw recording folder (reflex-vision --record); repeat: samples of all");
  app.add_option("--video", a.video, "video file");
  app.add_option("--device", a.device, "V4L2 device (live camera)");
  app.add_flag("--sim", a.sim, "the synthetic field (config/sim.yaml of the robot config)");
  app.add_option("--seed", a.seed, "synthetic field seed");
  app.add_option("--sim-config", a.sim_configs, "the synthetic field's config instead of the robot config's (e.g. one with robots: 0); repeat: samples of all");
  app.add_option("--patches", a.patches, "patches file (headless: no window)");
  app.add_option("--patches-out", a.patches_out, "window mode: where key w writes the painted patches");
  app.add_option("-o,--out", a.out, "write the fitted colours (e.g. config/colours.yaml or config/cameras/front.colours.yaml)");
  app.add_option("--colours", a.colours, "base colours: classes without patches are kept (default: the robot's)");
  app.add_option("--classes", a.classes, "fit only these classes; the others are kept from the base colours (none patches still count)");
  app.add_option("--report", a.report, "folder for the classified frames and histograms (PNG)");
  app.add_option("--mask-out", a.mask_out, "learn the self mask from the frames (field empty!) and write it (PNG)");
  app.add_option("--mask-share", a.mask_share, "share of frames a pixel must be 'not free' in")->capture_default_str();
  app.add_option("--mask-max-distance", a.mask_max_distance, "never mask beyond this floor distance (m, 0: no limit; default 1.5 for a perspective camera, none for omni)");
  app.add_option("--range", a.range, "colour range of the calibration: studio | full")->capture_default_str();
  app.add_option("--source-range", a.source_range, "range the frames come in (default: from the source / camera file)");
  app.add_option("--ball-class", a.ball_class, "class the ball is found in: ball | yellow (a yellow ball)")->capture_default_str();
  app.add_option("--margin", a.margin, "box margin, share of each class's span")->capture_default_str();
  app.add_option("--trim", a.trim, "outlier share dropped at each end")->capture_default_str();
  app.add_option("-n,--frames", a.frames, "frames to read (default: up to the last patched frame; 200 for a mask)");
  app.add_flag("--window", a.window, "paint in a HighGUI window (needs a display)");
  app.add_flag("--json", a.json, "print JSON");
}

// What one calibration run has opened and computes, shared by its modes.
struct Run {
  const Args& a;
  const pipeline::RobotConfig& cfg;
  int ci;
  const pipeline::CameraConfig& cc;
  const CameraAssets& cam;
  capture::ColourRange frames_range;
  SessionOptions so;
  nlohmann::json js;
  ColourConfig colours;
  bool fitted = false;
};

// Window mode: paint patches on frames in a HighGUI window, fit with f, save with s.
int window_mode(Run& r) {
  const Args& a = r.a;
  const auto& cc = r.cc;
  const auto& so = r.so;
  const auto& cfg = r.cfg;
  const int ci = r.ci;
    auto fr = Frames::open(cfg, ci);
    if (!fr) return die(fr.error().message);
    CalibrationSession s(cc.width, cc.height, so);
    ImageView v;
    int index = 0;
    for (const int n = a.frames > 0 ? a.frames : 30; index < n && fr->next(v); ++index) s.add_frame(v, index);
    if (s.frames() == 0) return die("the source gave no frame" + (fr->note().empty() ? std::string() : ": " + fr->note()));
    s.select(0);
    const std::string title = "reflex-calibrate " + cc.name;
    cv::namedWindow(title, cv::WINDOW_AUTOSIZE);
    cv::setMouseCallback(
        title, [](int e, int x, int y, int f, void* p) { static_cast<CalibrationSession*>(p)->on_mouse(e, x, y, f); }, &s);
    for (;;) {
      cv::imshow(title, s.canvas());
      const int key = cv::waitKey(30);
      if ((key & 0xff) == 'g' && fr->next(v)) s.add_frame(v, index++);  // grab another frame (a live camera)
      if (!s.on_key(key)) break;
    }
    cv::destroyWindow(title);
    if (!s.last_fit()) return die("nothing fitted (press f to fit, s to save)");
    std::printf("%s%s", fit_table(*s.last_fit()).c_str(),
                guidance_text(guidance(s.samples(), so.fit.range, controls_of(*fr, cc)), cc.name).c_str());
    return 0;
}

// Headless: stream the source(s), collect the samples of the patched frames. Returns the number
// of patched frames used.
Result<int> collect_samples(Run& r, const PatchSet& ps, CalibrationSession& s, std::vector<ClassSamples>& samples,
                            std::map<std::string, int>& current) {
  const int last = r.a.frames > 0 ? r.a.frames - 1 : ps.last_frame();
  int used = 0;
  for (int pass = 0; pass < passes(r.a); ++pass) {
    auto pcfg = camera_config(r.a, pass);
    if (!pcfg) return Unexpected<Error>{pcfg.error()};
    auto fr = Frames::open(*pcfg, r.ci);
    if (!fr) return Unexpected<Error>{fr.error()};
    ImageView v;
    int index = 0;
    for (; index <= last && fr->next(v); ++index) {
      CalibrationSession::collect(v, index, ps, r.frames_range, r.so.fit.range, samples);
      bool has = false;
      for (const auto& p : ps.patches) has = has || p.frame == index;
      if (has) {
        ++used;
        if (!r.a.report.empty() && pass == 0) s.add_frame(v, index);
      }
    }
    if (!fr->note().empty()) std::fprintf(stderr, "reflex-calibrate: %s\n", fr->note().c_str());
    if (index <= ps.last_frame())
      std::fprintf(stderr, "reflex-calibrate: the source ended at frame %d; patches of later frames are unused\n", index);
    if (pass == 0) current = controls_of(*fr, r.cc);
  }
  return used;
}

// The fit, its overlaps and the set-up advice as JSON.
void fit_json(nlohmann::json& js, const FitResult& r, const Guidance& g) {
  js["classes"] = nlohmann::json::array();
  for (const auto& f : r.classes)
    js["classes"].push_back({{"class", std::string(to_string(f.cls))}, {"samples", f.samples}, {"fitted", f.fitted},
                             {"y", {f.range.y_min, f.range.y_max}}, {"m", {f.range.m_min, f.range.m_max}},
                             {"p", {f.range.p_from, f.range.p_to}}, {"own", f.own}, {"none", f.none}});
  js["overlaps"] = nlohmann::json::array();
  for (const auto& o : r.overlaps)
    js["overlaps"].push_back({{"a", std::string(to_string(o.a))}, {"b", std::string(to_string(o.b))}, {"resolved", o.resolved}, {"how", o.how}});
  js["warnings"] = r.warnings;
  js["advice"] = nlohmann::json::array();
  for (const auto& ad : g.advice) js["advice"].push_back({{"control", ad.control}, {"why", ad.why}, {"suggested", ad.has_suggestion ? ad.suggested : -1}});
}

// --report: the classified frames and the histograms as PNG.
int write_report(const std::string& dir, CalibrationSession& s) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return die(dir + ": " + ec.message());
  auto session_fit = s.fit();
  (void)session_fit;
  for (int k = 0; k < s.frames(); ++k) {
    s.select(k);
    cv::imwrite(dir + "/calibrate_" + std::to_string(s.current_index()) + ".png", s.canvas());
  }
  if (const auto h = s.histograms(); !h.empty()) cv::imwrite(dir + "/histograms.png", h);
  return 0;
}

// Headless mode (--patches): fit the classes from the patches, print or write the result.
int headless(Run& r) {
  const Args& a = r.a;
  auto ps = load_patches(a.patches);
  if (!ps) return die(ps.error().message);
  if (!a.classes.empty()) {
    std::vector<ColourClass> keep;
    for (const auto& name : a.classes) {
      ColourClass c{};
      if (!colour_class_from_name(name, c)) return die("--classes: '" + name + "' is not a colour class");
      keep.push_back(c);
    }
    std::erase_if(ps->patches, [&](const Patch& p) { return !p.none && std::find(keep.begin(), keep.end(), p.cls) == keep.end(); });
  }
  std::vector<ClassSamples> samples;
  CalibrationSession s(r.cc.width, r.cc.height, r.so);
  s.set_patches(*ps);
  std::map<std::string, int> current;
  const auto used = collect_samples(r, *ps, s, samples, current);
  if (!used) return die(used.error().message);
  auto fit = fit_colours(samples, r.so.fit, &r.cam.colours);
  if (!fit) return die(fit.error().message);
  r.colours = fit->config;
  r.fitted = true;
  auto g = guidance(samples, r.so.fit.range, current);
  r.js["frames_used"] = *used;
  fit_json(r.js, *fit, g);
  if (!a.json) {
    std::printf("reflex-calibrate %s: %d patched frames (%s range in, %s range out)\n", r.cc.name.c_str(), *used,
                std::string(capture::to_string(r.frames_range)).c_str(), std::string(capture::to_string(r.so.fit.range)).c_str());
    std::printf("%s%s", fit_table(*fit).c_str(), guidance_text(g, r.cc.name).c_str());
  }
  if (!a.report.empty())
    if (const int rc = write_report(a.report, s); rc != 0) return rc;
  if (!a.out.empty()) {
    auto w = save_colour_config(r.colours, a.out);
    if (!w) return die(w.error().message);
    if (!a.json) std::printf("wrote %s\n", a.out.c_str());
  }
  return 0;
}

// The session's options from the command line.
SessionOptions session_options(const Args& a, ColourClass ball_class, capture::ColourRange frames_range, const CameraAssets& cam) {
  SessionOptions so;
  so.fit.range = *capture::colour_range_from_name(a.range);
  so.fit.ball_class = ball_class;
  so.fit.margin = a.margin;
  so.fit.trim = a.trim;
  so.frames = frames_range;
  so.base = cam.colours;
  so.patches_out = a.patches_out;
  so.colours_out = a.out;
  return so;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-calibrate: fit the colour classes of a camera from painted patches, advise its set-up, learn its self mask"};
  Args a;
  add_options(app, a);
  CLI11_PARSE(app, argc, argv);

  for (const auto* rg : {&a.range, &a.source_range})
    if (!rg->empty() && !capture::colour_range_from_name(*rg)) return die("'" + *rg + "' is not a colour range (studio | full)");
  ColourClass ball_class{};
  if (!colour_class_from_name(a.ball_class, ball_class)) return die("--ball-class: '" + a.ball_class + "' is not a colour class");
  auto cfg = camera_config(a);
  if (!cfg) return die(cfg.error().message);
  const int ci = cfg->camera_index(a.camera);
  const auto& cc = cfg->cameras[static_cast<std::size_t>(ci)];
  const std::string cam_file = cc.calibration.empty() ? "config/cameras/" + cc.name + ".yaml" : cc.calibration;
  auto cam = load_camera_assets(cc.name, cam_file, cc.width, cc.height, a.colours.empty() ? cfg->colours : a.colours);
  if (!cam) return die(cam.error().message);
  const auto frames_range = source_range(a, *cfg, cc, cam->vision);
  Run r{a, *cfg, ci, cc, *cam, frames_range, session_options(a, ball_class, frames_range, *cam), {}, cam->colours};
  r.js["camera"] = cc.name;
  r.js["frames_range"] = std::string(capture::to_string(frames_range));

  if (a.patches.empty() && (a.window || a.mask_out.empty())) {
    if (!(std::getenv("DISPLAY") && *std::getenv("DISPLAY")))
      return die("no display for the window ($DISPLAY is not set): give --patches FILE for the headless mode");
    return window_mode(r);
  }
  if (!a.patches.empty())
    if (const int rc = headless(r); rc != 0) return rc;
  if (!a.mask_out.empty()) {
    if (!r.fitted && a.colours.empty() && cfg->colours.empty() && cam->vision.colours.empty())
      std::fprintf(stderr, "reflex-calibrate: no colours for the self mask but the built-in defaults (give --colours or --patches)\n");
    if (const int rc = run_mask(a, *cfg, ci, *cam, r.colours, frames_range, r.js); rc != 0) return rc;
  }
  if (a.json) std::cout << r.js.dump(2) << "\n";
  return 0;
}
