// The MuJoCo world: Baxter's torso and right arm with a stylus, a table and a phone whose screen is a
// texture and a touchscreen. Physics (step, state), offscreen rendering (OSMesa by default, EGL with
// MUJOCO_GL=egl) and the touchscreen log. One World is used by one thread at a time (a call from a
// second thread while one is inside the World throws ConcurrentUse; see single_user.h); many Worlds
// may live in one process (each has its own mjData and, once it renders, its own GL context).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/body_reality.h"
#include "sim/gl_screen_texture.h"
#include "sim/joint_loop.h"
#include "sim/mujoco_errors.h"
#include "sim/single_user.h"
#include "sim/touchscreen.h"

namespace baxter::sim {

class OffscreenContext;

// The viewing pose of the scene's 7 arm joints: the hand camera 17 cm above the screen's centre looking
// straight down, the whole screen upright in view (found by IK on the scene). Python: sim.VIEWING_Q.
Eigen::VectorXd viewing_qpos();

struct WorldState {
  double time = 0;
  Eigen::VectorXd qpos, qvel, ctrl;
};

class World {
 public:
  // Loads an MJCF scene (urdf/scene.xml). Failure -> std::runtime_error with MuJoCo's text.
  explicit World(const std::string& scene_path);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // For code that builds on the same model (cpp/control's dynamics): use MuJoCo directly, through
  // call_guarded(), and call throw_if_warned(data(), ...) after stepping. Hold a claim() for as long
  // as the model or data are used, so that another thread's call raises instead of racing.
  const mjModel* model() const { return model_; }
  mjModel* model() { return model_; }
  const mjData* data() const { return data_; }
  mjData* data() { return data_; }
  const std::string& scene_path() const { return scene_path_; }
  // Marks this thread as the World's user until the claim goes (nests; ConcurrentUse if another
  // thread holds one). Every member below that reads or writes the model or data claims.
  SingleUser::Claim claim(const char* what) const { return SingleUser::Claim(user_, what); }

  int nq() const { return model_->nq; }
  int nv() const { return model_->nv; }
  int nu() const { return model_->nu; }
  double timestep() const { return model_->opt.timestep; }
  std::vector<std::string> actuator_names() const;  // = the arm joints they drive, in ctrl order
  Eigen::MatrixX2d ctrl_range() const;              // nu x 2 (the joint limits)

  // Physics. step() advances n timesteps with the current ctrl; after each it checks MuJoCo's warning
  // counters (instability, bad values, full contact buffers...) and throws MujocoError with MuJoCo's
  // text, and it feeds the touchscreen.
  void set_ctrl(const Eigen::VectorXd& ctrl);  // length nu; MuJoCo clamps to ctrlrange
  void step(int n = 1);
  void step(const Eigen::VectorXd& ctrl, int n);
  WorldState state() const;
  void set_state(const WorldState& s);  // then mj_forward, so poses and renders match the new state
  // qvel = 0, ctrl = qpos (hold still), mj_forward. std::invalid_argument for a NaN or infinite
  // entry (nothing changes), or a wrong length.
  void set_qpos(const Eigen::VectorXd& qpos);
  void reset();  // mj_resetData, clears the touchscreen log, ends a stall (pending faults stay)
  double time() const { return data_->time; }

  // Inverse dynamics on this World's model: the joint torques (nv) its actuators must apply for
  // accelerations qacc at (qpos, qvel) -- M qacc + Coriolis, less the passive forces (joint damping,
  // the gravity compensation) -- without contacts, on a scratch mjData (the state is untouched).
  // std::invalid_argument for a wrong length or a non-finite entry.
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& qpos, const Eigen::VectorXd& qvel,
                                   const Eigen::VectorXd& qacc) const;

  // Poses in the world frame (= Baxter's base frame) as 4x4 homogeneous matrices.
  Eigen::Matrix4d body_pose(const std::string& body) const;
  Eigen::Matrix4d geom_pose(const std::string& geom) const;
  Eigen::Matrix4d camera_pose(const std::string& camera) const;  // MuJoCo camera frame: looks along -z
  // Pinhole intrinsics of a camera rendered at width x height (fx = fy, principal point at the centre).
  Eigen::Matrix3d camera_intrinsics(const std::string& camera, int width, int height) const;
  std::vector<std::string> camera_names() const;

  // Placing things in the model (then mj_forward, so poses, contacts and renders follow at once).
  // A body without joints (the phone; its children follow) to a pose in the world frame: std::
  // invalid_argument for an unknown body, the world body, a body with joints (its pose is its qpos)
  // or a pose that is not a rigid transform.
  void set_body_pose(const std::string& body, const Eigen::Matrix4d& pose);
  // A camera's mount: its pose in its parent body's frame (the model's cam_pos, cam_quat).
  Eigen::Matrix4d camera_mount(const std::string& camera) const;
  void set_camera_mount(const std::string& camera, const Eigen::Matrix4d& pose_in_body);
  // A camera's velocity now: (linear m/s, angular rad/s), both in world axes, at the camera's origin.
  Eigen::Matrix<double, 6, 1> camera_velocity(const std::string& camera) const;
  // The headlight's ambient colour (the scene's uniform fill light), RGB in [0, 1].
  Eigen::Vector3d ambient_light() const;
  void set_ambient_light(const Eigen::Vector3d& rgb);

  // Rendering: an RGB image, row 0 at the top, height x width x 3 bytes. render_into writes it to
  // `out` (height x width x 3 bytes): GL reads into a buffer kept between frames, one flipped copy
  // goes to `out`, nothing is allocated after the first frame of a size.
  std::vector<std::uint8_t> render(const std::string& camera, int width, int height);
  void render_into(const std::string& camera, int width, int height, std::uint8_t* out);
  int max_render_width() const { return model_->vis.global.offwidth; }
  int max_render_height() const { return model_->vis.global.offheight; }
  std::string render_backend() const;  // "" until the first render
  // How the screen texture goes to GL: "partial" (the changed rectangles, gl_screen_texture.h),
  // "full" (mjr_uploadTexture), "" until the first render.
  std::string screen_upload() const;
  // Geoms the last render left out of the scene as hidden (hidden_geoms.h: the same frame, less work);
  // BAXTER2048_DRAW_HIDDEN=1 in the environment of a World's first render: none, every geom is drawn.
  int render_dropped() const;

  // The phone display: replaces the screen texture (width x height x 3 RGB, row 0 = top of the
  // screen); uploaded to the GL context before the next render, only where the picture differs from
  // the one there (gl_screen_texture.h: the texture GL holds is the one mjr_uploadTexture would make;
  // BAXTER2048_SCREEN_UPLOAD=full in the environment of a World's first render: mjr_uploadTexture).
  // `lut` (256 entries, or null): each byte of the picture goes through this table first (the screen's
  // brightness); with one, only what differs from the last picture given with the same table is looked up.
  void set_screen_texture(const std::uint8_t* rgb, int width, int height, const std::uint8_t* lut = nullptr);
  int screen_width_px() const;
  int screen_height_px() const;

  // The screen's true frame now (pose, size, pixels <-> world).
  ScreenFrame screen_frame() const {
    auto use = claim("screen_frame");
    return touchscreen_->screen_frame(model_, data_);
  }

  Touchscreen& touchscreen() { return *touchscreen_; }
  const Touchscreen& touchscreen() const { return *touchscreen_; }

  // The true arm, when it is not the model (a Reality's body; the robot plans on a World left as
  // loaded). apply_body_reality edits this World's model once (body_reality.h; std::logic_error the
  // second time); set_joint_loop puts Baxter's joint loop between the commands (set_ctrl, state().ctrl)
  // and the servos (joint_loop.h). Both keep the state as it is.
  void apply_body_reality(const BodyReality& body);
  void set_joint_loop(const JointLoopConfig& config);
  const JointLoopConfig& joint_loop() const { return loop_.config(); }
  // What the servos hold now: the commands after the loop's rate and latency (ground truth).
  Eigen::VectorXd servo_targets() const;
  // The joint encoders: the state with the loop's encoder noise on the arm's qpos and qvel (the same
  // until the next physics step); ctrl is the command.
  WorldState measured_state() const;

  // A fault: the next joint commanded to move (its command more than kStallMotion rad from where it
  // was when the stall was asked for) stalls for duration_s of world time: it is held (a friction of
  // 1 - torque_fraction of its servo's force limit), so its servo moves it only with what is left of
  // its torque, torque_fraction of the limit, and then only once the error is big enough to saturate
  // it; then it lets go. Stalls asked for while one is pending or on queue up. std::invalid_argument
  // for a fraction outside [0, 1), a duration that is not positive, or an arm whose servos are not
  // force-limited.
  struct Stall {
    int actuator = -1;
    double start = 0, end = 0;  // world times
    double torque_fraction = 0;
  };
  static constexpr double kStallMotion = 1e-3;
  void stall_next_motion(double torque_fraction, double duration_s);
  const std::vector<Stall>& stalls() const { return stalls_; }  // begun (the last may still be on)
  int stalls_pending() const { return static_cast<int>(pending_stalls_.size()); }

 private:
  struct Renderer;
  int id_of(int type, const std::string& name, const char* what) const;
  void forward();
  void update_stall(double time);
  void end_stall();
  struct PendingStall {
    double torque_fraction, duration;
    Eigen::VectorXd command;  // when it was asked for
  };

  std::string scene_path_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  mutable mjData* scratch_ = nullptr;  // inverse_dynamics', made at its first call
  int screen_texture_ = -1;
  std::vector<TexelRect> screen_changes_;  // where the screen texture differs from GL's copy
  std::vector<std::uint8_t> screen_source_, screen_lut_;  // the last picture given with a table, and the table
  std::unique_ptr<Touchscreen> touchscreen_;
  std::unique_ptr<Renderer> renderer_;
  JointLoop loop_;
  bool loop_active_ = false;   // the servos see the loop's targets, not the command
  bool body_applied_ = false;
  std::uint64_t steps_ = 0;    // physics steps taken (the encoders' noise is a function of it)
  std::vector<double> command_, target_;
  std::vector<PendingStall> pending_stalls_;
  std::vector<Stall> stalls_;
  bool stalling_ = false;
  double saved_friction_ = 0;
  SingleUser user_;
};

}  // namespace baxter::sim
