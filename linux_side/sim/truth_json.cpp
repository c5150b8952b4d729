// FrameTruth -> JSON.
#include "linux_side/sim/truth_json.hpp"

#include <chrono>

namespace reflex::sim {
namespace {

nlohmann::json point(const geometry::ImagePoint& p) { return nlohmann::json::array({p.u, p.v}); }

nlohmann::json camera(const CameraTruth& c) {
  nlohmann::json j{{"visible", c.visible}, {"pixels", c.pixels}, {"projected_pixels", c.projected_pixels}};
  if (c.centre_projects) j["centre"] = point(c.centre);
  if (c.contact_projects) j["contact"] = point(c.contact);
  if (!c.bbox.empty()) j["bbox"] = {c.bbox.x0, c.bbox.y0, c.bbox.x1, c.bbox.y1};
  if (c.pixels > 0) j["centroid"] = point(c.centroid);
  return j;
}

}  // namespace

nlohmann::json to_json(const FrameTruth& t) {
  nlohmann::json j;
  j["frame"] = t.frame;
  j["time_s"] = std::chrono::duration<double>(t.sim_time).count();
  j["robot"] = {{"x", t.robot.x}, {"y", t.robot.y}, {"heading_rad", t.robot.heading_rad},
                {"vx", t.robot.vx}, {"vy", t.robot.vy}, {"yaw_rate", t.robot.yaw_rate}};
  auto& objs = j["objects"] = nlohmann::json::array();
  for (const auto& o : t.all()) {
    objs.push_back({{"kind", to_string(o.kind)},
                    {"id", o.id},
                    {"world", {o.world_x, o.world_y}},
                    {"x_m", o.x_m},
                    {"y_m", o.y_m},
                    {"z_m", o.z_m},
                    {"distance_m", o.distance_m},
                    {"bearing_rad", o.bearing_rad},
                    {"nearest_m", o.nearest_m},
                    {"front", camera(o.in(CameraId::front))},
                    {"omni", camera(o.in(CameraId::omni))}});
  }
  auto& lines = j["omni_lines"] = nlohmann::json::array();
  for (const auto& l : t.line_samples())
    lines.push_back({{"type", to_string(l.type)}, {"x_m", l.x_m}, {"y_m", l.y_m}, {"omni", point(l.omni)}});
  return j;
}

}  // namespace reflex::sim
