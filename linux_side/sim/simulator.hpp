// The synthetic field: a deterministic, seeded RoboCup MSL world (our robot on a path, a moving
// ball, other robots) rendered by the front (perspective, distorted) and omni (radial) cameras as
// YUYV 4:2:2 into caller buffers, with the ground truth of every frame. After create() nothing
// allocates: step() and render() work in buffers sized at construction.
// Models: the front camera ray-casts spheres (ball), cylinders (posts, robots) and boxes (goals)
// through the calibrated lens (distortion included); the omni camera is an ideal top-down radial
// view, so objects appear as their floor footprints (a robot's nearest dark pixel is its nearest
// point). Both read their rays / floor points from the one geometry::GroundModel the trackers use.
// Effects (config/sim.yaml effects:, each switched and scaled there: shading and highlights and
// texture of the ball, soft shadows, carpet variation and seams, white balance, exposure, motion
// blur, sensor noise and chroma specks, our own bumper / body / mirror supports, clutter beyond the
// carpet, illumination gradient, vignetting, studio or full colour range) change pixels, never the
// truth.
//
//   auto sim = reflex::sim::Simulator::load("config/sim.yaml", 320, 240);
//   std::vector<std::uint8_t> buf(sim->frame_bytes());
//   sim->step(std::chrono::milliseconds(50));
//   sim->render(CameraId::front, buf);            // then sim->truth().ball().in(CameraId::front)
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "linux_side/geometry/camera_model.hpp"
#include "linux_side/geometry/ground_model.hpp"
#include "linux_side/sim/config.hpp"
#include "linux_side/sim/truth.hpp"
#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::sim {

enum class RenderError : std::uint8_t { ok, buffer_too_small, bad_stride };
constexpr const char* to_string(RenderError e) noexcept {
  switch (e) {
    case RenderError::ok: return "ok";
    case RenderError::buffer_too_small: return "destination buffer shorter than stride * height";
    case RenderError::bad_stride: return "stride shorter than a YUYV row (2 * width)";
  }
  return "?";
}

/// What a pixel of a render shows (see Simulator::labels()).
enum class Surface : std::uint8_t { floor, carpet, line, background, own_robot, clutter, object };

inline constexpr int kMaxWidth = 1280;
inline constexpr int kMaxHeight = 960;

class Simulator {
 public:
  /// [init-only] A world from specs and the two cameras' calibrations (at any resolution of the
  /// output's aspect ratio; they are scaled to width x height). width even, 2..1280, height
  /// 2..960. Errors name what to fix.
  static Result<Simulator> create(const SimSpec& sim, const FieldSpec& field, const geometry::CameraModel& front,
                                  const geometry::CameraModel& omni, int width, int height);
  /// [init-only] The same, reading config/sim.yaml and the field and camera files it names
  /// (relative paths resolve against the working directory, then against the sim file's folder's
  /// parent, so "config/..." works from the repository root and from config/).
  static Result<Simulator> load(const std::string& sim_yaml, int width, int height);
  /// [init-only] The same with a spec already read (and perhaps changed, e.g. another seed):
  /// loads the field and camera files it names, resolving them as above against `sim_yaml`.
  static Result<Simulator> load(const SimSpec& spec, const std::string& sim_yaml, int width, int height);

  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  ~Simulator();

  /// [rt-safe: no allocation, no syscall] Advance the world by dt (split into <= 10 ms sub-steps).
  void step(Duration dt) noexcept;
  /// [rt-safe: no allocation] Render `cam` at the current world state into dst (YUYV, rows of
  /// `stride` bytes, 0 = 2 * width) and fill that camera's part of truth(). The destination is
  /// checked first; nothing is written on error.
  RenderError render(CameraId cam, std::span<std::uint8_t> dst, std::size_t stride = 0) noexcept;

  /// The truth as of the last step() (world part) and the last render of each camera.
  const FrameTruth& truth() const noexcept;
  /// The camera models at the output resolution (what the trackers should use).
  const geometry::CameraModel& camera(CameraId cam) const noexcept;
  /// The image-to-ground model the renderer of `cam` reads (at the output resolution).
  const geometry::GroundModel& ground(CameraId cam) const noexcept;
  /// Per-pixel surface labels of `cam`'s last render (row-major, width * height); surface_of()
  /// says what a label is (and, for objects, which one in FrameTruth order). For tests and for
  /// writing calibration patches from a known scene.
  std::span<const std::uint8_t> labels(CameraId cam) const noexcept;
  static Surface surface_of(std::uint8_t label, int* object = nullptr) noexcept;
  const SimSpec& spec() const noexcept;
  const FieldSpec& field() const noexcept;
  int width() const noexcept;
  int height() const noexcept;
  /// Bytes of one tightly packed frame (2 * width * height).
  std::size_t frame_bytes() const noexcept;

 private:
  struct Impl;
  explicit Simulator(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reflex::sim
