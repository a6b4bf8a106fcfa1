#include "sim/world.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "sim/gravity_compensation.h"
#include "sim/hidden_geoms.h"
#include "sim/offscreen_context.h"

namespace baxter::sim {

namespace {
const char* kTipGeom = "stylus_tip_geom";
const char* kScreenGeom = "screen";
const char* kScreenTexture = "screen";

Eigen::Matrix4d pose_of(const mjtNum* pos, const mjtNum* mat) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T(r, c) = mat[3 * r + c];
    T(r, 3) = pos[r];
  }
  return T;
}
}  // namespace

Eigen::VectorXd viewing_qpos() {
  Eigen::VectorXd q(7);
  q << 0.1706, -0.2011, 0.7794, 1.069, -0.933, 1.0299, 0.1874;
  return q;
}

// The GL side of a World, made at its first render.
struct World::Renderer {
  std::unique_ptr<OffscreenContext> gl;
  mjvScene scene;
  mjvOption option;
  mjvCamera camera;
  mjrContext context;
  std::vector<std::uint8_t> pixels;  // the last frame as GL reads it (bottom-up), reused
  std::unique_ptr<ScreenTexture> screen;
  bool drop_hidden = true;  // drop_hidden_geoms before each frame
  int dropped = 0;          // ... and what it dropped from the last one

  explicit Renderer(const mjModel* m) : gl(OffscreenContext::create()) {
    mjv_defaultScene(&scene);
    mjv_defaultOption(&option);
    mjv_defaultCamera(&camera);
    mjr_defaultContext(&context);
    mjvScene* s = &scene;
    mjrContext* c = &context;
    call_guarded("mjv_makeScene", [m, s] { mjv_makeScene(m, s, 2000); });
    try {
      call_guarded("mjr_makeContext", [m, c] { mjr_makeContext(m, c, mjFONTSCALE_100); });
      call_guarded("mjr_setBuffer", [c] { mjr_setBuffer(mjFB_OFFSCREEN, c); });
    } catch (...) {
      mjv_freeScene(&scene);
      throw;
    }
    if (context.currentBuffer != mjFB_OFFSCREEN) {
      mjr_freeContext(&context);
      mjv_freeScene(&scene);
      throw std::runtime_error("MuJoCo could not make its offscreen framebuffer");
    }
  }
  ~Renderer() {
    try {
      gl->make_current();
      mjr_freeContext(&context);
    } catch (...) {
      // The context is going away with the World either way.
    }
    mjv_freeScene(&scene);
  }
};

World::World(const std::string& scene_path) : scene_path_(scene_path), user_("sim::World of " + scene_path) {
  install_mujoco_handlers();
  install_gravity_compensation();
  if (!std::ifstream(scene_path).good()) {
    throw std::runtime_error("cannot open MuJoCo scene '" + scene_path + "' (no such file or not readable)");
  }
  char error[1024] = "";
  mjModel* m = nullptr;
  const char* path = scene_path.c_str();
  call_guarded("mj_loadXML", [&m, path, &error] { m = mj_loadXML(path, nullptr, error, sizeof(error)); });
  if (!m) throw std::runtime_error("cannot load MuJoCo scene '" + scene_path + "': " + error);
  model_ = m;
  try {
    mjData* d = nullptr;
    call_guarded("mj_makeData", [m, &d] { d = mj_makeData(m); });
    data_ = d;
    screen_texture_ = id_of(mjOBJ_TEXTURE, kScreenTexture, "texture");
    touchscreen_ = std::make_unique<Touchscreen>(model_, kTipGeom, kScreenGeom, screen_width_px(), screen_height_px());
    loop_.configure(model_, JointLoopConfig{});
    forward();
  } catch (...) {
    if (data_) mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
}

World::~World() {
  renderer_.reset();
  forget_nominal_masses(model_);
  if (scratch_) mj_deleteData(scratch_);
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

int World::id_of(int type, const std::string& name, const char* what) const {
  int id = mj_name2id(model_, type, name.c_str());
  if (id >= 0) return id;
  int count = 0;
  switch (type) {
    case mjOBJ_BODY: count = model_->nbody; break;
    case mjOBJ_GEOM: count = model_->ngeom; break;
    case mjOBJ_CAMERA: count = model_->ncam; break;
    case mjOBJ_TEXTURE: count = model_->ntex; break;
    default: break;
  }
  std::string known;
  for (int i = 0; i < count; ++i) {
    const char* n = mj_id2name(model_, type, i);
    if (n && *n) known += (known.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument(std::string("no ") + what + " named '" + name + "' in " + scene_path_ +
                              " (there are: " + known + ")");
}

void World::forward() {
  mjModel* m = model_;
  mjData* d = data_;
  clear_warnings(d);
  call_guarded("mj_forward", [m, d] { mj_forward(m, d); });
  throw_if_warned(d, "mj_forward");
}

std::vector<std::string> World::actuator_names() const {
  std::vector<std::string> names;
  for (int i = 0; i < model_->nu; ++i) names.emplace_back(mj_id2name(model_, mjOBJ_ACTUATOR, i));
  return names;
}

Eigen::MatrixX2d World::ctrl_range() const {
  Eigen::MatrixX2d r(model_->nu, 2);
  for (int i = 0; i < model_->nu; ++i) {
    r(i, 0) = model_->actuator_ctrlrange[2 * i];
    r(i, 1) = model_->actuator_ctrlrange[2 * i + 1];
  }
  return r;
}

void World::set_ctrl(const Eigen::VectorXd& ctrl) {
  auto use = claim("set_ctrl");
  if (ctrl.size() != model_->nu) {
    throw std::invalid_argument("ctrl has length " + std::to_string(ctrl.size()) + ", expected " +
                                std::to_string(model_->nu) + " (one position target a joint)");
  }
  for (int i = 0; i < model_->nu; ++i) {
    if (!std::isfinite(ctrl[i])) throw std::invalid_argument("ctrl[" + std::to_string(i) + "] is not finite");
    data_->ctrl[i] = ctrl[i];
  }
}

void World::step(const Eigen::VectorXd& ctrl, int n) {
  set_ctrl(ctrl);
  step(n);
}

void World::step(int n) {
  auto use = claim("step");
  if (n < 0) throw std::invalid_argument("step: n must be >= 0, got " + std::to_string(n));
  mjModel* m = model_;
  mjData* d = data_;
  for (int k = 0; k < n; ++k) {
    clear_warnings(d);
    double t = d->time;
    if (stalling_ || !pending_stalls_.empty()) update_stall(t);
    if (loop_active_) {
      // The servos act on the loop's targets for this step; the command is back in ctrl after it.
      command_.assign(d->ctrl, d->ctrl + m->nu);
      target_.resize(m->nu);
      loop_.servo_targets(m, d, t, target_.data());
      std::copy(target_.begin(), target_.end(), d->ctrl);
      try {
        call_guarded("mj_step", [m, d] { mj_step(m, d); });
      } catch (...) {
        std::copy(command_.begin(), command_.end(), d->ctrl);
        throw;
      }
      std::copy(command_.begin(), command_.end(), d->ctrl);
    } else {
      call_guarded("mj_step", [m, d] { mj_step(m, d); });
    }
    ++steps_;
    throw_if_warned(d, "mj_step");
    for (int i = 0; i < m->nq; ++i) {
      if (!std::isfinite(d->qpos[i])) {
        throw MujocoError("simulation diverged: qpos[" + std::to_string(i) + "] is not finite at t = " +
                          std::to_string(d->time));
      }
    }
    touchscreen_->update(m, d, t);
  }
}

void World::apply_body_reality(const BodyReality& body) {
  auto use = claim("apply_body_reality");
  if (body_applied_) throw std::logic_error("apply_body_reality: this World's body was already made the true one");
  baxter::sim::apply_body_reality(model_, data_, body, touchscreen_->tip_geom(), touchscreen_->screen_geom());
  body_applied_ = true;
}

void World::set_joint_loop(const JointLoopConfig& config) {
  auto use = claim("set_joint_loop");
  loop_.configure(model_, config);
  loop_.reset(data_->ctrl, data_->time);
  loop_active_ = config.command_hz != 0 || config.latency_s != 0 || config.backlash_rad != 0;
}

Eigen::VectorXd World::servo_targets() const {
  auto use = claim("servo_targets");
  if (!loop_active_) return Eigen::Map<const Eigen::VectorXd>(data_->ctrl, model_->nu);
  return loop_.held();
}

WorldState World::measured_state() const {
  auto use = claim("measured_state");
  WorldState s;
  s.time = data_->time;
  loop_.read(model_, data_, steps_, &s.qpos, &s.qvel);
  s.ctrl = Eigen::Map<const Eigen::VectorXd>(data_->ctrl, model_->nu);
  return s;
}

void World::stall_next_motion(double torque_fraction, double duration_s) {
  auto use = claim("stall_next_motion");
  if (!(torque_fraction >= 0 && torque_fraction < 1)) {
    throw std::invalid_argument("stall_next_motion: torque_fraction must be in [0, 1), got " +
                                std::to_string(torque_fraction));
  }
  if (!(duration_s > 0) || !std::isfinite(duration_s)) {
    throw std::invalid_argument("stall_next_motion: duration_s must be > 0, got " + std::to_string(duration_s));
  }
  for (int i = 0; i < model_->nu; ++i) {
    if (!model_->actuator_forcelimited[i]) {
      throw std::invalid_argument(std::string("stall_next_motion: actuator '") +
                                  mj_id2name(model_, mjOBJ_ACTUATOR, i) + "' has no force limit to cut");
    }
  }
  pending_stalls_.push_back({torque_fraction, duration_s, Eigen::Map<const Eigen::VectorXd>(data_->ctrl, model_->nu)});
}

void World::update_stall(double time) {
  if (stalling_) {
    const Stall& s = stalls_.back();
    if (time >= s.end - 1e-9 || time < s.start - 1e-9) end_stall();  // over, or the clock was set back
  }
  if (stalling_ || pending_stalls_.empty()) return;
  const PendingStall& p = pending_stalls_.front();
  for (int i = 0; i < model_->nu; ++i) {
    if (std::abs(data_->ctrl[i] - p.command[i]) <= kStallMotion) continue;
    Stall s;
    s.actuator = i;
    s.start = time;
    s.end = time + p.duration;
    s.torque_fraction = p.torque_fraction;
    const int dof = model_->jnt_dofadr[model_->actuator_trnid[2 * i]];
    const double limit = std::max(std::abs(model_->actuator_forcerange[2 * i]),
                                  std::abs(model_->actuator_forcerange[2 * i + 1]));
    saved_friction_ = model_->dof_frictionloss[dof];
    model_->dof_frictionloss[dof] = saved_friction_ + (1.0 - p.torque_fraction) * limit;
    stalls_.push_back(s);
    stalling_ = true;
    pending_stalls_.erase(pending_stalls_.begin());
    return;
  }
}

void World::end_stall() {
  if (!stalling_) return;
  const int i = stalls_.back().actuator;
  model_->dof_frictionloss[model_->jnt_dofadr[model_->actuator_trnid[2 * i]]] = saved_friction_;
  stalling_ = false;
}

WorldState World::state() const {
  auto use = claim("state");
  WorldState s;
  s.time = data_->time;
  s.qpos = Eigen::Map<const Eigen::VectorXd>(data_->qpos, model_->nq);
  s.qvel = Eigen::Map<const Eigen::VectorXd>(data_->qvel, model_->nv);
  s.ctrl = Eigen::Map<const Eigen::VectorXd>(data_->ctrl, model_->nu);
  return s;
}

void World::set_state(const WorldState& s) {
  auto check = [](const Eigen::VectorXd& v, int n, const char* what) {
    if (v.size() != n) {
      throw std::invalid_argument(std::string("state.") + what + " has length " + std::to_string(v.size()) +
                                  ", expected " + std::to_string(n));
    }
  };
  auto use = claim("set_state");
  check(s.qpos, model_->nq, "qpos");
  check(s.qvel, model_->nv, "qvel");
  check(s.ctrl, model_->nu, "ctrl");
  if (!std::isfinite(s.time)) throw std::invalid_argument("state.time is not finite");
  data_->time = s.time;
  // Values are copied as given (NaN included) so that MuJoCo's own checks report bad states.
  Eigen::Map<Eigen::VectorXd>(data_->qpos, model_->nq) = s.qpos;
  Eigen::Map<Eigen::VectorXd>(data_->qvel, model_->nv) = s.qvel;
  Eigen::Map<Eigen::VectorXd>(data_->ctrl, model_->nu) = s.ctrl;
  loop_.reset(data_->ctrl, data_->time);  // a state set is a state at rest in the loop too
  forward();
}

void World::set_qpos(const Eigen::VectorXd& qpos) {
  if (!qpos.allFinite()) {
    int i = 0;
    while (std::isfinite(qpos[i])) ++i;
    throw std::invalid_argument("set_qpos: qpos[" + std::to_string(i) + "] is " + std::to_string(qpos[i]) +
                                ", not a finite joint position (the world is unchanged)");
  }
  WorldState s = state();
  s.qpos = qpos;
  s.qvel = Eigen::VectorXd::Zero(model_->nv);
  if (qpos.size() == model_->nu) s.ctrl = qpos;
  set_state(s);
}

void World::reset() {
  auto use = claim("reset");
  mj_resetData(model_, data_);
  end_stall();
  touchscreen_->clear();
  loop_.reset(data_->ctrl, data_->time);
  forward();
}

Eigen::Matrix4d World::body_pose(const std::string& body) const {
  auto use = claim("body_pose");
  int id = id_of(mjOBJ_BODY, body, "body");
  return pose_of(data_->xpos + 3 * id, data_->xmat + 9 * id);
}

Eigen::Matrix4d World::geom_pose(const std::string& geom) const {
  auto use = claim("geom_pose");
  int id = id_of(mjOBJ_GEOM, geom, "geom");
  return pose_of(data_->geom_xpos + 3 * id, data_->geom_xmat + 9 * id);
}

Eigen::Matrix4d World::camera_pose(const std::string& camera) const {
  auto use = claim("camera_pose");
  int id = id_of(mjOBJ_CAMERA, camera, "camera");
  return pose_of(data_->cam_xpos + 3 * id, data_->cam_xmat + 9 * id);
}

Eigen::Matrix3d World::camera_intrinsics(const std::string& camera, int width, int height) const {
  int id = id_of(mjOBJ_CAMERA, camera, "camera");
  if (width <= 0 || height <= 0) throw std::invalid_argument("camera_intrinsics: width and height must be > 0");
  double f = 0.5 * height / std::tan(0.5 * model_->cam_fovy[id] * M_PI / 180.0);
  Eigen::Matrix3d K;
  K << f, 0, 0.5 * width, 0, f, 0.5 * height, 0, 0, 1;
  return K;
}

std::vector<std::string> World::camera_names() const {
  std::vector<std::string> names;
  for (int i = 0; i < model_->ncam; ++i) names.emplace_back(mj_id2name(model_, mjOBJ_CAMERA, i));
  return names;
}

namespace {
void check_rigid(const Eigen::Matrix4d& pose, const std::string& what) {
  if (!pose.allFinite()) throw std::invalid_argument(what + ": the pose has non-finite entries");
  const Eigen::Matrix3d R = pose.topLeftCorner<3, 3>();
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double row = (pose.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  if (orth > 1e-6 || R.determinant() < 0 || row > 1e-12) {
    throw std::invalid_argument(what + ": the pose is not a rigid transform (|R^T R - I| = " +
                                std::to_string(orth) + ", det R = " + std::to_string(R.determinant()) +
                                ", bottom row off (0 0 0 1) by " + std::to_string(row) + ")");
  }
}

void set_pos_quat(const Eigen::Matrix4d& local, mjtNum* pos, mjtNum* quat) {
  mjtNum mat[9];
  for (int r = 0; r < 3; ++r) {
    pos[r] = local(r, 3);
    for (int c = 0; c < 3; ++c) mat[3 * r + c] = local(r, c);
  }
  mju_mat2Quat(quat, mat);
  mju_normalize4(quat);
}

Eigen::Matrix4d pose_of_quat(const mjtNum* pos, const mjtNum* quat) {
  mjtNum mat[9];
  mju_quat2Mat(mat, quat);
  return pose_of(pos, mat);
}
}  // namespace

void World::set_body_pose(const std::string& body, const Eigen::Matrix4d& pose) {
  auto use = claim("set_body_pose");
  const int id = id_of(mjOBJ_BODY, body, "body");
  const std::string what = "set_body_pose('" + body + "')";
  if (id == 0) throw std::invalid_argument(what + ": the world body does not move");
  if (model_->body_jntnum[id] > 0) {
    throw std::invalid_argument(what + ": the body has " + std::to_string(model_->body_jntnum[id]) +
                                " joint(s), so its pose is its joints' (set_qpos), not a placement");
  }
  check_rigid(pose, what);
  const int parent = model_->body_parentid[id];
  Eigen::Matrix4d local = pose;
  if (parent != 0) {
    forward();  // the parent's pose for the current qpos (after mj_step, xpos is the step's start)
    local = pose_of(data_->xpos + 3 * parent, data_->xmat + 9 * parent).inverse() * pose;
  }
  set_pos_quat(local, model_->body_pos + 3 * id, model_->body_quat + 4 * id);
  forward();
}

Eigen::Matrix4d World::camera_mount(const std::string& camera) const {
  auto use = claim("camera_mount");
  const int id = id_of(mjOBJ_CAMERA, camera, "camera");
  return pose_of_quat(model_->cam_pos + 3 * id, model_->cam_quat + 4 * id);
}

void World::set_camera_mount(const std::string& camera, const Eigen::Matrix4d& pose_in_body) {
  auto use = claim("set_camera_mount");
  const int id = id_of(mjOBJ_CAMERA, camera, "camera");
  check_rigid(pose_in_body, "set_camera_mount('" + camera + "')");
  set_pos_quat(pose_in_body, model_->cam_pos + 3 * id, model_->cam_quat + 4 * id);
  forward();
}

Eigen::VectorXd World::inverse_dynamics(const Eigen::VectorXd& qpos, const Eigen::VectorXd& qvel,
                                        const Eigen::VectorXd& qacc) const {
  auto use = claim("inverse_dynamics");
  if (qpos.size() != model_->nq || qvel.size() != model_->nv || qacc.size() != model_->nv) {
    throw std::invalid_argument("inverse_dynamics: qpos, qvel, qacc must have lengths " + std::to_string(model_->nq) +
                                ", " + std::to_string(model_->nv) + ", " + std::to_string(model_->nv));
  }
  if (!qpos.allFinite() || !qvel.allFinite() || !qacc.allFinite()) {
    throw std::invalid_argument("inverse_dynamics: qpos, qvel and qacc must be finite");
  }
  mjModel* m = model_;
  if (!scratch_) call_guarded("mj_makeData", [this, m] { scratch_ = mj_makeData(m); });
  mjData* d = scratch_;
  Eigen::Map<Eigen::VectorXd>(d->qpos, m->nq) = qpos;
  Eigen::Map<Eigen::VectorXd>(d->qvel, m->nv) = qvel;
  Eigen::Map<Eigen::VectorXd>(d->qacc, m->nv) = qacc;
  const int flags = m->opt.disableflags;
  m->opt.disableflags |= mjDSBL_CONTACT;
  try {
    call_guarded("mj_inverse", [m, d] { mj_inverse(m, d); });
  } catch (...) {
    m->opt.disableflags = flags;
    throw;
  }
  m->opt.disableflags = flags;
  return Eigen::Map<const Eigen::VectorXd>(d->qfrc_inverse, m->nv);
}

Eigen::Matrix<double, 6, 1> World::camera_velocity(const std::string& camera) const {
  auto use = claim("camera_velocity");
  const int id = id_of(mjOBJ_CAMERA, camera, "camera");
  mjtNum res[6];
  mj_objectVelocity(model_, data_, mjOBJ_CAMERA, id, res, 0);  // (angular, linear), world axes
  Eigen::Matrix<double, 6, 1> v;
  v << res[3], res[4], res[5], res[0], res[1], res[2];
  return v;
}

Eigen::Vector3d World::ambient_light() const {
  auto use = claim("ambient_light");
  const float* a = model_->vis.headlight.ambient;
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

void World::set_ambient_light(const Eigen::Vector3d& rgb) {
  auto use = claim("set_ambient_light");
  if (!rgb.allFinite() || rgb.minCoeff() < 0) {
    throw std::invalid_argument("set_ambient_light: the colour must be finite and >= 0");
  }
  for (int i = 0; i < 3; ++i) model_->vis.headlight.ambient[i] = static_cast<float>(rgb[i]);
}

int World::screen_width_px() const { return model_->tex_width[screen_texture_]; }
int World::screen_height_px() const { return model_->tex_height[screen_texture_]; }

void World::set_screen_texture(const std::uint8_t* rgb, int width, int height, const std::uint8_t* lut) {
  if (width != screen_width_px() || height != screen_height_px()) {
    throw std::invalid_argument("screen texture must be " + std::to_string(screen_height_px()) + " x " +
                                std::to_string(screen_width_px()) + " x 3 (height x width x RGB), got " +
                                std::to_string(height) + " x " + std::to_string(width) + " x 3");
  }
  auto use = claim("set_screen_texture");
  std::uint8_t* tex = model_->tex_rgb + model_->tex_adr[screen_texture_];
  const std::size_t bytes = std::size_t(width) * height * 3;
  std::vector<TexelRect> changed;
  if (!lut) {
    screen_source_.clear();
    changed = changed_rects(tex, rgb, width, height);
  } else if (screen_source_.size() == bytes && std::equal(lut, lut + 256, screen_lut_.begin())) {
    changed = changed_rects(screen_source_.data(), rgb, width, height);
  } else {  // a first picture through this table: all of it
    screen_source_.resize(bytes);
    screen_lut_.assign(lut, lut + 256);
    changed = {{0, 0, width, height}};
  }
  if (changed.empty()) return;  // the same picture: nothing to upload
  for (const TexelRect& r : changed) {
    for (int y = r.y0; y < r.y1; ++y) {
      const std::size_t at = (std::size_t(y) * width + r.x0) * 3, n = std::size_t(r.x1 - r.x0) * 3;
      if (!lut) {
        std::memcpy(tex + at, rgb + at, n);
        continue;
      }
      std::memcpy(screen_source_.data() + at, rgb + at, n);
      for (std::size_t i = at; i < at + n; ++i) tex[i] = lut[rgb[i]];
    }
  }
  add_changes(screen_changes_, changed);
}

std::string World::render_backend() const { return renderer_ ? renderer_->gl->backend() : ""; }

std::string World::screen_upload() const {
  if (!renderer_) return "";
  return renderer_->screen->partial() ? "partial" : "full";
}

int World::render_dropped() const { return renderer_ ? renderer_->dropped : 0; }

std::vector<std::uint8_t> World::render(const std::string& camera, int width, int height) {
  std::vector<std::uint8_t> image(std::size_t(width > 0 ? width : 0) * (height > 0 ? height : 0) * 3);
  render_into(camera, width, height, image.data());
  return image;
}

void World::render_into(const std::string& camera, int width, int height, std::uint8_t* out) {
  auto use = claim("render");
  int cam = id_of(mjOBJ_CAMERA, camera, "camera");
  if (width <= 0 || height <= 0 || width > max_render_width() || height > max_render_height()) {
    throw std::invalid_argument("render size " + std::to_string(width) + " x " + std::to_string(height) +
                                " is outside 1.." + std::to_string(max_render_width()) + " x 1.." +
                                std::to_string(max_render_height()) + " (the scene's offscreen buffer)");
  }
  if (!renderer_) {
    auto made = std::make_unique<Renderer>(model_);
    const char* upload = std::getenv("BAXTER2048_SCREEN_UPLOAD");
    const char* hidden = std::getenv("BAXTER2048_DRAW_HIDDEN");
    made->drop_hidden = !(hidden && std::string(hidden) == "1");
    made->screen = std::make_unique<ScreenTexture>(model_, &made->context, screen_texture_, made->gl->backend(),
                                                   upload && std::string(upload) == "full");
    renderer_ = std::move(made);
    screen_changes_.clear();  // mjr_makeContext uploaded every texture as it is now
  }
  Renderer& r = *renderer_;
  r.gl->make_current();
  const mjModel* m = model_;
  mjData* d = data_;
  mjrContext* con = &r.context;
  if (!screen_changes_.empty()) {
    r.screen->upload(m, con, screen_changes_);
    screen_changes_.clear();
  }
  r.camera.type = mjCAMERA_FIXED;
  r.camera.fixedcamid = cam;
  mjvScene* scn = &r.scene;
  mjvOption* opt = &r.option;
  mjvCamera* vcam = &r.camera;
  // GL's rows run bottom-up: read into the renderer's buffer (kept between frames), flip into `out`.
  r.pixels.resize(std::size_t(width) * height * 3);
  std::uint8_t* buf = r.pixels.data();
  mjrRect viewport = {0, 0, width, height};
  int* dropped = &r.dropped;
  const bool drop = r.drop_hidden;
  call_guarded("mjr_render", [m, d, scn, opt, vcam, con, viewport, buf, dropped, drop] {
    mjv_updateScene(m, d, opt, nullptr, vcam, mjCAT_ALL, scn);
    *dropped = drop ? drop_hidden_geoms(scn, viewport.width, viewport.height) : 0;
    mjr_setBuffer(mjFB_OFFSCREEN, con);
    mjr_render(viewport, scn, con);
    mjr_readPixels(buf, nullptr, viewport, con);
  });
  const std::size_t row = std::size_t(width) * 3;
  for (int y = 0; y < height; ++y) std::memcpy(out + y * row, buf + (height - 1 - y) * row, row);
}

}  // namespace baxter::sim
