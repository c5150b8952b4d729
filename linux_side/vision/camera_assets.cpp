// One camera's vision assets from its camera file.
#include "linux_side/vision/camera_assets.hpp"

namespace reflex::vision {

Result<CameraAssets> load_camera_assets(const std::string& name, const std::string& file, int width, int height,
                                        const std::string& robot_colours) {
  CameraAssets a;
  a.name = name;
  auto m = geometry::CameraModel::load(file);
  if (!m) {
    a.geometry_error = m.error().message;
    a.warnings.push_back("camera '" + name + "': no geometry (" + m.error().message + "): ground positions off");
  } else {
    if (m->width() != width || m->height() != height) {
      auto s = m->scaled_to(width, height);
      if (!s) return fail(s.error().code, file + ": " + s.error().message);
      m = std::move(s);
    }
    auto g = geometry::GroundModel::create(*m);
    if (!g) return fail(g.error().code, file + ": " + g.error().message);
    a.ground = std::make_unique<geometry::GroundModel>(std::move(*g));
  }
  if (auto v = load_camera_vision(file, width, height)) {
    a.vision = std::move(*v);
  } else if (v.error().code == Errc::not_found && !m) {
    a.vision.file = file;  // no camera file at all: said above
  } else {
    return Unexpected<Error>{v.error()};
  }
  for (auto& w : a.vision.warnings) a.warnings.push_back("camera '" + name + "': " + w);
  const std::string colours = !a.vision.colours.empty() ? a.vision.colours : robot_colours;
  if (colours.empty()) {
    a.colours = default_colour_config();
    a.warnings.push_back("camera '" + name + "': no colour calibration given: built-in defaults (the simulator's palette)");
  } else {
    auto c = load_colour_config(colours);
    if (!c) return Unexpected<Error>{c.error()};
    a.colours = std::move(*c);
  }
  a.table = std::make_unique<ColourTable>(compile(a.colours, a.vision.range));
  return a;
}

}  // namespace reflex::vision
