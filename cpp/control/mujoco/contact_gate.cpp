#include "control/mujoco/contact_gate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace baxter::control {

namespace {

double norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// World position of a point given in the geom frame.
void to_world(const mjData* d, int g, const double* local, double* world) {
  const mjtNum* R = d->geom_xmat + 9 * g;  // row-major, geom frame -> world
  const mjtNum* p = d->geom_xpos + 3 * g;
  for (int i = 0; i < 3; ++i) world[i] = p[i] + R[3 * i] * local[0] + R[3 * i + 1] * local[1] + R[3 * i + 2] * local[2];
}

// A world point in the geom frame.
void to_local(const mjData* d, int g, const double* world, double* local) {
  const mjtNum* R = d->geom_xmat + 9 * g;
  const mjtNum* p = d->geom_xpos + 3 * g;
  const double r[3] = {world[0] - p[0], world[1] - p[1], world[2] - p[2]};
  for (int i = 0; i < 3; ++i) local[i] = R[i] * r[0] + R[3 + i] * r[1] + R[6 + i] * r[2];
}

}  // namespace

ContactGate::ContactGate(const mjModel* m, double slack) : model_(m), slack_(slack) {
  if (!m) throw std::invalid_argument("ContactGate: model is null");
  if (!(slack >= 0)) throw std::invalid_argument("ContactGate: slack must be >= 0");
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) usable_ = false;
  }

  // Covering spheres, in the geom frame.
  spheres_.resize(m->ngeom);
  for (int g = 0; g < m->ngeom; ++g) {
    const mjtNum* size = m->geom_size + 3 * g;
    const int type = m->geom_type[g];
    if (type == mjGEOM_SPHERE) {
      spheres_[g].push_back({{0, 0, 0}, size[0]});
    } else if (type == mjGEOM_CAPSULE || type == mjGEOM_CYLINDER) {
      // Axis z, half-length size[1], split in 4: each point is within size[0] of the axis and its
      // axis point within h/4 of a piece's midpoint.
      const int n = 4;
      const double piece = size[1] / n;
      const double radius =
          type == mjGEOM_CAPSULE ? size[0] + piece : std::sqrt(size[0] * size[0] + piece * piece);
      for (int k = 0; k < n; ++k) spheres_[g].push_back({{0, 0, -size[1] + (2 * k + 1) * piece}, radius});
    } else if (type != mjGEOM_PLANE && type != mjGEOM_HFIELD) {
      spheres_[g].push_back({{0, 0, 0}, m->geom_rbound[g]});
    }
  }

  // Lever arms: for each geom, the joints between it and the world and a bound on the distance from
  // each joint's anchor to any point of the geom.
  lever_.resize(m->ngeom);
  for (int g = 0; g < m->ngeom; ++g) {
    const int body = m->geom_bodyid[g];
    if (m->body_mocapid[body] >= 0 && (m->geom_contype[g] || m->geom_conaffinity[g])) usable_ = false;
    double below = norm3(m->geom_pos + 3 * g) + m->geom_rbound[g];  // body origin -> geom points
    for (int b = body; b > 0; b = m->body_parentid[b]) {
      if (m->body_mocapid[b] >= 0 && (m->geom_contype[g] || m->geom_conaffinity[g])) usable_ = false;
      for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
        const double R = m->jnt_type[j] == mjJNT_SLIDE ? 1.0 : norm3(m->jnt_pos + 3 * j) + below;
        lever_[g].push_back({m->jnt_dofadr[j], R});
      }
      below += norm3(m->body_pos + 3 * b);
    }
  }

  // Candidate pairs.
  for (int a = 0; a < m->ngeom; ++a) {
    for (int b = a + 1; b < m->ngeom; ++b) {
      // MuJoCo never collides geoms of one body or of bodies welded together (no joint between them,
      // e.g. two bodies fixed to the world).
      if (m->body_weldid[m->geom_bodyid[a]] == m->body_weldid[m->geom_bodyid[b]]) continue;
      const bool compatible =
          (m->geom_contype[a] & m->geom_conaffinity[b]) || (m->geom_contype[b] & m->geom_conaffinity[a]);
      if (!compatible) continue;
      pairs_.push_back({a, b, std::max(m->geom_margin[a], m->geom_margin[b]), false});
    }
  }
  for (int p = 0; p < m->npair; ++p) {
    pairs_.push_back({m->pair_geom1[p], m->pair_geom2[p], m->pair_margin[p], true});
  }
  for (const Pair& p : pairs_) {
    // A plane or height field against a plane or height field is not bounded here.
    if (spheres_[p.geom1].empty() && spheres_[p.geom2].empty()) usable_ = false;
  }
}

double ContactGate::pair_bound(const mjData* d, const Pair& p) const {
  const mjModel* m = model_;
  int a = p.geom1, b = p.geom2;
  // Put the box or plane (if any) second: its exact shape is used, the other's spheres.
  auto solid = [m](int g) { return m->geom_type[g] == mjGEOM_BOX || m->geom_type[g] == mjGEOM_PLANE; };
  if (solid(a) && !solid(b)) std::swap(a, b);
  // Two solids: the smaller one's spheres against the larger one's exact shape (a plane is never a's).
  if (solid(a) && solid(b) &&
      (m->geom_type[a] == mjGEOM_PLANE || (m->geom_type[b] != mjGEOM_PLANE && m->geom_rbound[a] > m->geom_rbound[b]))) {
    std::swap(a, b);
  }
  if (spheres_[a].empty()) std::swap(a, b);  // a hfield: use the other geom's spheres against its sphere-less shape
  if (spheres_[a].empty()) return -std::numeric_limits<double>::infinity();
  const int type_b = m->geom_type[b];
  if (type_b == mjGEOM_HFIELD) return -std::numeric_limits<double>::infinity();
  double bound = std::numeric_limits<double>::infinity();
  for (const Sphere& s : spheres_[a]) {
    double c[3];
    to_world(d, a, s.center, c);
    double dist;
    if (type_b == mjGEOM_BOX || type_b == mjGEOM_PLANE) {
      double l[3];
      to_local(d, b, c, l);
      if (type_b == mjGEOM_PLANE) {
        dist = l[2];  // MuJoCo's plane is the half space z <= 0 of its frame
      } else {
        const mjtNum* size = m->geom_size + 3 * b;
        double out[3];
        for (int i = 0; i < 3; ++i) out[i] = l[i] - std::min(std::max(l[i], -size[i]), size[i]);
        dist = norm3(out);
      }
      dist -= s.radius;
    } else {
      dist = std::numeric_limits<double>::infinity();
      for (const Sphere& t : spheres_[b]) {
        double e[3];
        to_world(d, b, t.center, e);
        const double r[3] = {c[0] - e[0], c[1] - e[1], c[2] - e[2]};
        dist = std::min(dist, norm3(r) - s.radius - t.radius);
      }
    }
    bound = std::min(bound, dist);
  }
  return bound;
}

double ContactGate::motion_bound(int geom, const mjtNum* qpos, const mjtNum* kin_qpos) const {
  double moved = 0;
  // nq == nv for hinge and slide joints: a dof's qpos address equals its dof address.
  for (const auto& [dof, R] : lever_[geom]) moved += std::abs(qpos[dof] - kin_qpos[dof]) * R;
  return moved;
}

bool ContactGate::impossible(const mjData* d, const Pair& p, const mjtNum* qpos, const mjtNum* kin_qpos) const {
  const double b = pair_bound(d, p) - motion_bound(p.geom1, qpos, kin_qpos) -
                   motion_bound(p.geom2, qpos, kin_qpos) - p.margin - slack_;
  return b > 0;  // false for NaN too
}

ContactGate::Possible ContactGate::possible(const mjData* d, const mjtNum* qpos, const mjtNum* kin_qpos) const {
  if (!usable_) return Possible::kAny;
  bool explicit_possible = false;
  for (const Pair& p : pairs_) {
    if (impossible(d, p, qpos, kin_qpos)) continue;
    if (!p.explicit_pair) return Possible::kAny;
    explicit_possible = true;
  }
  return explicit_possible ? Possible::kExplicitPairs : Possible::kNone;
}

}  // namespace baxter::control
