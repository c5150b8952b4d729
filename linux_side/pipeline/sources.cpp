// Synthetic, raw-recording and video-file frame sources, and the raw recorder (see sources.hpp).
#include "linux_side/pipeline/sources.hpp"

#include <sys/stat.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "linux_side/capture/colour_range.hpp"
#include "linux_side/capture/v4l2_source.hpp"
#include "linux_side/sim/config.hpp"
#include "linux_side/sim/simulator.hpp"

namespace reflex::pipeline {

namespace {

// The metadata of a frame these sources make themselves: stamped when it was made (there is no
// driver timestamp to carry).
capture::FrameMeta made_now(std::uint64_t sequence, std::size_t bytes) {
  capture::FrameMeta m;
  m.sequence = sequence;
  m.capture_time = Clock::now();
  m.bytes_used = static_cast<std::uint32_t>(bytes);
  return m;
}

capture::FrameFormat format_of(const CameraConfig& c) {
  capture::FrameFormat f;
  f.width = c.width;
  f.height = c.height;
  f.fps = c.fps;
  f.format = vision::PixelFormat::yuyv;
  return f;
}

class SyntheticSource final : public capture::FrameSource {
 public:
  SyntheticSource(sim::Simulator s, sim::CameraId cam, const CameraConfig& c, std::uint64_t seed)
      : sim_(std::move(s)), cam_(cam), fmt_(format_of(c)), period_(c.period()), seed_(seed), name_(c.name) {}
  capture::FrameFormat format() const override { return fmt_; }
  Result<void> start() override { return {}; }
  Result<capture::FrameMeta> next(std::span<std::uint8_t> dst, Duration) override {
    if (n_ > 0) sim_.step(period_);
    const auto e = sim_.render(cam_, dst);
    if (e != sim::RenderError::ok) return fail(Errc::invalid_argument, std::string("synthetic render: ") + sim::to_string(e));
    return made_now(n_++, fmt_.bytes());
  }
  void stop() override {}
  bool self_paced() const override { return false; }
  const sim::FrameTruth& truth() const noexcept { return sim_.truth(); }
  std::string describe() const override {
    return "synthetic " + name_ + " " + std::to_string(fmt_.width) + "x" + std::to_string(fmt_.height) + " seed " +
           std::to_string(seed_);
  }

 private:
  sim::Simulator sim_;
  sim::CameraId cam_;
  capture::FrameFormat fmt_;
  Duration period_;
  std::uint64_t seed_;
  std::string name_;
  std::uint64_t n_ = 0;
};

class RawSource final : public capture::FrameSource {
 public:
  static Result<std::unique_ptr<RawSource>> open(const std::string& dir, const CameraConfig& c) {
    std::unique_ptr<RawSource> s(new RawSource());
    s->fmt_ = format_of(c);
    s->loop_ = c.loop;
    s->path_ = dir + "/" + c.name + ".yuyv";
    const auto index = dir + "/" + c.name + ".index";
    std::ifstream in(index);
    if (!in) return fail(Errc::not_found, index + ": cannot open the recording index (record one with --record DIR)");
    std::string magic;
    int version = 0, w = 0, h = 0;
    std::uint32_t fourcc = 0;
    double fps = 0;
    in >> magic >> version >> w >> h >> fourcc >> fps;
    if (magic != "reflex-raw" || version != 1) return fail(Errc::parse, index + ":1: not a reflex-raw 1 index");
    if (w != c.width || h != c.height)
      return fail(Errc::size_mismatch, index + ": recorded at " + std::to_string(w) + "x" + std::to_string(h) +
                                           ", camera '" + c.name + "' is configured " + std::to_string(c.width) + "x" +
                                           std::to_string(c.height));
    std::uint64_t seq = 0;
    long long t = 0;
    while (in >> seq >> t) ++s->frames_;
    if (s->frames_ == 0) return fail(Errc::parse, index + ": no frames");
    s->file_ = std::fopen(s->path_.c_str(), "rb");
    if (!s->file_) return Unexpected<Error>{errno_error(Errc::not_found, s->path_)};
    // A recording cut short (the recorder was killed, the disk filled) holds fewer whole frames
    // than its index: the end of what is there is the end of the recording.
    struct stat st {};
    if (::fstat(::fileno(s->file_), &st) == 0) {
      const auto whole = static_cast<std::uint64_t>(st.st_size) / s->fmt_.bytes();
      if (whole == 0) return fail(Errc::parse, s->path_ + ": no complete frame (the recording is empty or cut short)");
      if (whole < s->frames_) {
        std::fprintf(stderr, "capture %s: %s holds %llu whole frames, its index %llu: playing the %llu that are there\n",
                     c.name.c_str(), s->path_.c_str(), static_cast<unsigned long long>(whole),
                     static_cast<unsigned long long>(s->frames_), static_cast<unsigned long long>(whole));
        s->frames_ = whole;
      }
    }
    return s;
  }
  ~RawSource() override {
    if (file_) std::fclose(file_);
  }
  capture::FrameFormat format() const override { return fmt_; }
  Result<void> start() override { return {}; }
  Result<capture::FrameMeta> next(std::span<std::uint8_t> dst, Duration) override {
    if (pos_ == frames_) {
      if (!loop_) return fail(Errc::not_found, path_ + ": end of recording");
      pos_ = 0;
      std::rewind(file_);
    }
    const auto b = fmt_.bytes();
    if (dst.size() < b) return fail(Errc::invalid_argument, path_ + ": the pool's slot is smaller than a frame");
    if (std::fread(dst.data(), 1, b, file_) != b) {
      if (std::ferror(file_)) return Unexpected<Error>{errno_error(Errc::io, path_ + ": read error")};
      // Shorter than at open (truncated meanwhile): that is where the recording ends.
      frames_ = pos_;
      if (!loop_ || frames_ == 0) return fail(Errc::not_found, path_ + ": end of recording (the file ended early)");
      pos_ = 0;
      std::rewind(file_);
      return next(dst, Duration{});
    }
    ++pos_;
    return made_now(n_++, b);
  }
  void stop() override {}
  bool self_paced() const override { return false; }
  std::string describe() const override { return "raw recording " + path_ + " (" + std::to_string(frames_) + " frames)"; }

 private:
  RawSource() = default;
  capture::FrameFormat fmt_;
  bool loop_ = true;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t frames_ = 0, pos_ = 0, n_ = 0;
};

class VideoSource final : public capture::FrameSource {
 public:
  static Result<std::unique_ptr<VideoSource>> open(const std::string& path, const CameraConfig& c) {
    std::unique_ptr<VideoSource> s(new VideoSource());
    s->fmt_ = format_of(c);
    s->loop_ = c.loop;
    s->path_ = path;
    if (!s->cap_.open(path)) return fail(Errc::not_found, path + ": OpenCV cannot open this video file");
    return s;
  }
  capture::FrameFormat format() const override { return fmt_; }
  Result<void> start() override { return {}; }
  Result<capture::FrameMeta> next(std::span<std::uint8_t> dst, Duration) override {
    if (!cap_.read(bgr_) || bgr_.empty()) {
      if (!loop_ || n_ == 0) return fail(Errc::not_found, path_ + ": end of video");
      cap_.set(cv::CAP_PROP_POS_FRAMES, 0);
      if (!cap_.read(bgr_) || bgr_.empty()) return fail(Errc::io, path_ + ": cannot read after rewinding");
    }
    if (bgr_.cols != fmt_.width || bgr_.rows != fmt_.height) cv::resize(bgr_, bgr_, cv::Size(fmt_.width, fmt_.height));
    if (dst.size() < fmt_.bytes()) return fail(Errc::invalid_argument, "destination too small");
    // Studio range, as the cameras deliver it (one convention end to end: linux_side/capture/colour_range.hpp).
    if (!capture::bgr_to_yuyv(bgr_, capture::ColourRange::studio, dst))
      return fail(Errc::invalid_argument, path_ + ": frame is not 8-bit BGR of an even width");
    return made_now(n_++, fmt_.bytes());
  }
  void stop() override {}
  bool self_paced() const override { return false; }
  std::string describe() const override { return "video " + path_; }

 private:
  VideoSource() = default;
  capture::FrameFormat fmt_;
  bool loop_ = true;
  std::string path_;
  cv::VideoCapture cap_;
  cv::Mat bgr_;
  std::uint64_t n_ = 0;
};

}  // namespace

const sim::FrameTruth* synthetic_truth(const capture::FrameSource& src) noexcept {
  const auto* s = dynamic_cast<const SyntheticSource*>(&src);
  return s ? &s->truth() : nullptr;
}

capture::V4l2Config v4l2_config(const CameraConfig& c) {
  capture::V4l2Config v;
  v.device = c.source_path;
  v.format.width = c.width;
  v.format.height = c.height;
  v.format.fps = c.fps;
  for (const auto& k : c.controls) v.controls.push_back(capture::V4l2ControlSetting{k.name, k.value});
  return v;
}

Result<std::unique_ptr<capture::FrameSource>> make_source(const RobotConfig& cfg, int camera) {
  const auto& c = cfg.cameras[static_cast<std::size_t>(camera)];
  switch (c.source) {
    case SourceKind::synthetic: {
      auto spec = sim::load_sim(cfg.sim.config);
      if (!spec) return Unexpected<Error>{spec.error()};
      if (cfg.sim.seed != 0) spec->seed = cfg.sim.seed;
      auto s = sim::Simulator::load(*spec, cfg.sim.config, c.width, c.height);
      if (!s) return Unexpected<Error>{s.error()};
      const auto id = c.name == "omni" ? sim::CameraId::omni : sim::CameraId::front;
      return std::unique_ptr<capture::FrameSource>(new SyntheticSource(std::move(*s), id, c, spec->seed));
    }
    case SourceKind::raw: {
      auto s = RawSource::open(c.source_path, c);
      if (!s) return Unexpected<Error>{s.error()};
      return std::unique_ptr<capture::FrameSource>(std::move(*s));
    }
    case SourceKind::video: {
      auto s = VideoSource::open(c.source_path, c);
      if (!s) return Unexpected<Error>{s.error()};
      return std::unique_ptr<capture::FrameSource>(std::move(*s));
    }
    case SourceKind::v4l2: {
      auto s = capture::V4l2Source::open(v4l2_config(c));
      if (!s) return Unexpected<Error>{Error{s.error().code, "cameras." + c.name + ": " + s.error().message}};
      return std::unique_ptr<capture::FrameSource>(std::move(*s));
    }
  }
  return fail(Errc::invalid_argument, "unknown source");
}

Result<std::unique_ptr<RawRecorder>> RawRecorder::create(const std::string& dir, const std::string& camera,
                                                         const capture::FrameFormat& f) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return fail(Errc::io, dir + ": cannot create the recording directory: " + ec.message());
  std::unique_ptr<RawRecorder> r(new RawRecorder());
  const auto fp = dir + "/" + camera + ".yuyv", ip = dir + "/" + camera + ".index";
  r->frames_ = std::fopen(fp.c_str(), "wb");
  r->index_ = std::fopen(ip.c_str(), "w");
  if (!r->frames_ || !r->index_) return Unexpected<Error>{errno_error(Errc::io, "cannot write " + fp)};
  std::fprintf(r->index_, "reflex-raw 1 %d %d %u %g\n", f.width, f.height, static_cast<unsigned>(f.format), f.fps);
  return r;
}

RawRecorder::~RawRecorder() {
  if (frames_) std::fclose(frames_);
  if (index_) std::fclose(index_);
}

Result<void> RawRecorder::write(const std::uint8_t* data, std::size_t bytes, std::uint64_t seq, TimePoint t) {
  if (std::fwrite(data, 1, bytes, frames_) != bytes) return Unexpected<Error>{errno_error(Errc::io, "raw recording")};
  std::fprintf(index_, "%llu %lld\n", static_cast<unsigned long long>(seq),
               static_cast<long long>(t.time_since_epoch().count()));
  return {};
}

}  // namespace reflex::pipeline
