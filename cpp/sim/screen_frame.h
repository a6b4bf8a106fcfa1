// The phone's glass as a person reading the phone sees it, in world coordinates: where the screen is,
// how big it is, and its pixels <-> the world, both ways. Pixels: x to the right, y down, (0, 0) at the
// top-left corner of the display (the touchscreen's and the display's convention).
//
// The world's true frame comes from the screen geom (screen_frame_of_geom, World::screen_frame); a
// frame is plain data, so a planner can be given an estimate instead.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>

namespace baxter::sim {

struct ScreenFrame {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // centre of the glass' outer surface
  Eigen::Vector3d right = Eigen::Vector3d::UnitX();  // unit axes: screen right, screen up, and the
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();     // normal pointing out of the glass
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double half_width = 0, half_height = 0;  // m, along right and up
  int width_px = 0, height_px = 0;         // the display's pixel grid over the glass

  // The world point `height_above` the glass (along normal; negative: into it) under pixel (x, y).
  // Not clipped to the screen.
  Eigen::Vector3d pixel_to_world(double x_px, double y_px, double height_above = 0) const;
  // A world point projected along the normal onto the screen, in pixels. Not clipped.
  Eigen::Vector2d world_to_pixel(const Eigen::Vector3d& point) const;
};

// The frame of a box geom, from d's current kinematics: the box's local x is screen right, y screen up,
// z out of the glass, and its +z face is the glass' outer surface. std::invalid_argument for a geom
// that is not a box or a pixel size that is not positive.
ScreenFrame screen_frame_of_geom(const mjModel* m, const mjData* d, int geom, int width_px, int height_px);

}  // namespace baxter::sim
