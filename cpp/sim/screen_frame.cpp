#include "sim/screen_frame.h"

#include <stdexcept>
#include <string>

namespace baxter::sim {

Eigen::Vector3d ScreenFrame::pixel_to_world(double x_px, double y_px, double height_above) const {
  const double lx = (x_px / width_px * 2 - 1) * half_width;
  const double ly = (1 - y_px / height_px * 2) * half_height;
  return center + lx * right + ly * up + height_above * normal;
}

Eigen::Vector2d ScreenFrame::world_to_pixel(const Eigen::Vector3d& point) const {
  const double lx = (point - center).dot(right), ly = (point - center).dot(up);
  return {(lx + half_width) / (2 * half_width) * width_px, (half_height - ly) / (2 * half_height) * height_px};
}

ScreenFrame screen_frame_of_geom(const mjModel* m, const mjData* d, int geom, int width_px, int height_px) {
  if (geom < 0 || geom >= m->ngeom) throw std::invalid_argument("screen frame: no geom " + std::to_string(geom));
  if (m->geom_type[geom] != mjGEOM_BOX) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, geom);
    throw std::invalid_argument(std::string("screen frame: geom '") + (name ? name : "?") + "' is not a box");
  }
  if (width_px <= 0 || height_px <= 0) throw std::invalid_argument("screen frame: pixel size must be positive");
  ScreenFrame s;
  const mjtNum* R = d->geom_xmat + 9 * geom;  // row-major; columns are the geom's axes
  s.right = Eigen::Vector3d(R[0], R[3], R[6]);
  s.up = Eigen::Vector3d(R[1], R[4], R[7]);
  s.normal = Eigen::Vector3d(R[2], R[5], R[8]);
  s.center = Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * geom) + m->geom_size[3 * geom + 2] * s.normal;
  s.half_width = m->geom_size[3 * geom];
  s.half_height = m->geom_size[3 * geom + 1];
  s.width_px = width_px;
  s.height_px = height_px;
  return s;
}

}  // namespace baxter::sim
