// The phone's screen texture on the GL side: a new picture re-uploads only the rectangles that changed.
//
// mjr_uploadTexture re-specifies the whole 640 x 1380 texture (glTexImage2D) and regenerates all its
// mipmaps (glGenerateMipmap), a few ms on llvmpipe for a move that changes a few cells and the score.
// Here level 0 gets the changed rectangles (glTexSubImage2D), levels 1 and 2 (exact halvings when the
// size is a multiple of 4) are recomputed on the CPU for those rectangles only, and the small levels
// from 3 on are left to glGenerateMipmap from level 2 (GL_TEXTURE_BASE_LEVEL 2). The texture then holds
// exactly what mjr_uploadTexture would have made -- provided the CPU halving is the driver's own: that
// is checked once, on the context, against glGenerateMipmap (a random scratch texture and the screen's
// own levels); where it differs (another driver) or a GL function is missing, `partial()` is false and
// every upload is mjr_uploadTexture, as before.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <string>
#include <vector>

namespace baxter::sim {

// A rectangle of texels [x0, x1) x [y0, y1), row 0 at the top of the picture (= GL's row 0).
struct TexelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// The rectangles where `a` and `b` (width x height x 3 bytes) differ: runs of changed rows (joined over
// gaps of fewer than kJoinRows rows), each with the columns its rows changed in. Empty: identical.
std::vector<TexelRect> changed_rects(const std::uint8_t* a, const std::uint8_t* b, int width, int height);
// Adds `more` to the rectangles still to upload (beyond a few: their bounding box).
void add_changes(std::vector<TexelRect>& pending, const std::vector<TexelRect>& more);

class ScreenTexture {
 public:
  // The model's texture `texid` on `con` (MuJoCo's context, current, the texture as mjr_makeContext
  // uploaded it); `backend` is the OffscreenContext's ("osmesa" or "egl"), for the GL entry points.
  // full_only: never partial (every upload is mjr_uploadTexture).
  ScreenTexture(const mjModel* m, const mjrContext* con, int texid, const std::string& backend, bool full_only);
  // The model's picture of the texture has changed within `rects` (any number; empty: nowhere).
  void upload(const mjModel* m, const mjrContext* con, const std::vector<TexelRect>& rects);
  bool partial() const { return partial_; }

 private:
  struct Gl;
  const Gl* gl_ = nullptr;
  int texid_ = -1;
  unsigned name_ = 0;  // the GL texture
  int width_ = 0, height_ = 0;
  bool partial_ = false;
  std::vector<std::uint8_t> level1_, level2_;  // the texture's levels 1 and 2 as GL holds them
};

}  // namespace baxter::sim
