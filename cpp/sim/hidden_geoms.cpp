#include "sim/hidden_geoms.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <vector>

namespace baxter::sim {
namespace {

using Vec = Eigen::Vector3d;

constexpr double kInsideM = 1e-4;  // the corner rays cross this far inside the face's edges, at least
constexpr double kBeyondM = 1e-4;  // a dropped geom lies this far beyond the face's plane, at least

Vec axis(const mjvGeom& g, int k) { return {g.mat[k], g.mat[3 + k], g.mat[6 + k]}; }  // the geom's local axis k
Vec pos(const mjvGeom& g) { return {g.pos[0], g.pos[1], g.pos[2]}; }

// The corners of a box that holds the geom as drawn; false for a kind whose extent is not its size
// (meshes, height fields, decorations) or an infinite plane.
bool extent(const mjvGeom& g, std::vector<Vec>& corners) {
  Vec half;
  switch (g.type) {
    case mjGEOM_PLANE:
      if (!(g.size[0] > 0 && g.size[1] > 0)) return false;
      half = {g.size[0], g.size[1], 0.0};
      break;
    case mjGEOM_BOX:
    case mjGEOM_SPHERE:
    case mjGEOM_ELLIPSOID:
    case mjGEOM_CYLINDER:
      half = {g.size[0], g.size[1], g.size[2]};
      break;
    case mjGEOM_CAPSULE:
      half = {g.size[0], g.size[1], g.size[2] + g.size[0]};
      break;
    default:
      return false;
  }
  corners.clear();
  for (int i = 0; i < 8; ++i) {
    corners.push_back(pos(g) + ((i & 1) ? 1 : -1) * half[0] * axis(g, 0) + ((i & 2) ? 1 : -1) * half[1] * axis(g, 1) +
                      ((i & 4) ? 1 : -1) * half[2] * axis(g, 2));
  }
  return true;
}

bool opaque_box(const mjvGeom& g) {
  return g.type == mjGEOM_BOX && g.rgba[3] >= 0.995f && g.reflectance == 0.0f;
}

}  // namespace

int drop_hidden_geoms(mjvScene* scn, int width, int height) {
  if (width <= 0 || height <= 0 || scn->ngeom == 0 || scn->stereo != mjSTEREO_NONE || scn->enabletransform ||
      scn->flags[mjRND_WIREFRAME]) {
    return 0;
  }
  for (int i = 0; i < scn->nlight; ++i) {
    if (scn->lights[i].castshadow && scn->flags[mjRND_SHADOW]) return 0;
  }
  for (int i = 0; i < scn->ngeom; ++i) {
    if (scn->geoms[i].reflectance > 0 && scn->flags[mjRND_REFLECTION]) return 0;
  }
  // The view as mjr_render sets it up (setView, mjr_lookAt): the rays through the viewport's corners.
  const mjvGLCamera cam = mjv_averageCamera(scn->camera, scn->camera + 1);
  const Vec eye(cam.pos[0], cam.pos[1], cam.pos[2]);
  const Vec forward = Vec(cam.forward[0], cam.forward[1], cam.forward[2]).normalized();
  const Vec right = forward.cross(Vec(cam.up[0], cam.up[1], cam.up[2])).normalized();
  const Vec up = right.cross(forward);
  const double near = cam.frustum_near, far = cam.frustum_far;
  const double half_w = 0.5 * width / height * (cam.frustum_top - cam.frustum_bottom);
  std::array<Vec, 4> rays;
  for (int i = 0; i < 4; ++i) {
    const double x = cam.frustum_center + ((i & 1) ? half_w : -half_w);
    const double y = (i & 2) ? cam.frustum_top : cam.frustum_bottom;
    rays[i] = near * forward + x * right + y * up;  // reaches the near plane at t = 1
  }
  // The faces that every ray of the view crosses; their boxes are drawn, whatever else is dropped.
  struct Face {
    Vec c, n;
  };
  std::vector<Face> faces;
  std::vector<char> occluder(scn->ngeom, 0);
  for (int b = 0; b < scn->ngeom; ++b) {
    const mjvGeom& box = scn->geoms[b];
    if (!opaque_box(box)) continue;
    for (int face = 0; face < 6; ++face) {
      const int k = face / 2;
      const Vec n = (face % 2 ? 1.0 : -1.0) * axis(box, k);
      const Vec c = pos(box) + box.size[k] * n;
      if ((eye - c).dot(n) <= 0) continue;  // the camera is behind this face
      bool fills = true;
      for (const Vec& d : rays) {
        const double dn = d.dot(n);
        const double t = dn < 0 ? (c - eye).dot(n) / dn : -1.0;
        if (!(t > 1.0 && t * near < far)) {
          fills = false;
          break;
        }
        const Vec p = eye + t * d - c;
        for (int j = 0; j < 3 && fills; ++j) {
          if (j != k && !(std::abs(p.dot(axis(box, j))) <= box.size[j] - kInsideM)) fills = false;
        }
        if (!fills) break;
      }
      if (fills) {
        faces.push_back({c, n});
        occluder[b] = 1;
      }
    }
  }
  if (faces.empty()) return 0;
  std::vector<Vec> corners;
  std::vector<char> hidden(scn->ngeom, 0);
  int dropped = 0;
  for (int g = 0; g < scn->ngeom; ++g) {
    if (occluder[g] || !extent(scn->geoms[g], corners)) continue;
    for (const Face& f : faces) {
      bool beyond = true;
      for (const Vec& p : corners) beyond = beyond && (p - f.c).dot(f.n) < -kBeyondM;
      if (beyond) {
        hidden[g] = 1;
        ++dropped;
        break;
      }
    }
  }
  if (dropped == 0) return 0;
  int kept = 0;
  for (int g = 0; g < scn->ngeom; ++g) {
    if (!hidden[g]) scn->geoms[kept++] = scn->geoms[g];
  }
  scn->ngeom = kept;
  return dropped;
}

}  // namespace baxter::sim
