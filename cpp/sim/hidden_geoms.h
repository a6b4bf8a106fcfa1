// Geoms that no pixel of a frame can show, left out of the scene before it is drawn. llvmpipe
// rasterises and depth-tests every triangle it is given, hidden or not, and with 4 samples a pixel:
// the floor's grid behind the table under the hand camera costs 4 ms of a 17 ms frame and colours no
// sample of it.
//
// The test is exact, not a guess: an opaque box face that every ray of the view crosses (the four rays
// through the viewport's corners cross its plane inside the face, between the near and far planes:
// the view's rays form a convex cone and the face is convex, so every ray between them does too) hides
// whatever lies wholly beyond its plane, and such geoms are dropped; the rest keep their order, so the
// frame is the same to the last bit. Nothing is dropped where a hidden geom could still show: a light
// that casts shadows, a reflective geom, a stereo view, wireframe, or a scene transform.
#pragma once
#include <mujoco/mujoco.h>

namespace baxter::sim {

// Drops from `scn` (after mjv_updateScene, before mjr_render with a viewport of width x height)
// the geoms that an opaque box face filling the whole view hides; returns how many it dropped.
int drop_hidden_geoms(mjvScene* scn, int width, int height);

}  // namespace baxter::sim
