// Baxter's joint loop as the true arm has it, between the commands the robot sends and its servos:
// - commands are sampled at command_hz (0: every physics step) and reach the servos latency_s later,
//   each held until the next one arrives;
// - a backlash dead band: the servo pulls only on the part of its error beyond backlash_rad / 2 (within
//   it the joint floats, gravity-compensated, on its damping);
// - the joint encoders read the true position plus Gaussian noise (encoder_noise_rad), and a velocity
//   with the noise of that position differenced over one command period.
// The model's loop -- every field 0 -- is exact: the servo target is the command, the encoders the truth.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <vector>

namespace baxter::sim {

struct JointLoopConfig {
  double command_hz = 0;         // 0: the command reaches the servo at every physics step
  double latency_s = 0;          // command -> servo
  double backlash_rad = 0;       // dead band, full width
  double encoder_noise_rad = 0;  // standard deviation of each position reading
  std::uint64_t seed = 0;        // of the encoder noise
  bool exact() const { return command_hz == 0 && latency_s == 0 && backlash_rad == 0 && encoder_noise_rad == 0; }
};

class JointLoop {
 public:
  // The actuators must each drive one joint (the arm's position servos). std::invalid_argument for
  // negative or non-finite settings.
  void configure(const mjModel* m, const JointLoopConfig& config);
  const JointLoopConfig& config() const { return config_; }

  // Forgets the commands in flight: the servos hold `command` (nu values) from `time` on.
  void reset(const double* command, double time);

  // The servo targets for a physics step starting at `time` (nu values into `target`), given the
  // command now (d->ctrl) and the joints' positions (d->qpos). Time running backwards (a state was
  // set) resets the loop to the command.
  void servo_targets(const mjModel* m, const mjData* d, double time, double* target);

  // The last servo targets (before the dead band): what the servos were asked to hold (ground truth).
  const Eigen::VectorXd& held() const { return held_; }

  // Encoder readings of the actuated joints at physics step `step` (a counter: the same step, the same
  // noise): qpos and qvel of the whole model with noise added on the actuated joints.
  void read(const mjModel* m, const mjData* d, std::uint64_t step, Eigen::VectorXd* qpos, Eigen::VectorXd* qvel) const;

 private:
  struct Sample {
    double arrival;
    Eigen::VectorXd command;
  };
  JointLoopConfig config_;
  std::vector<int> qadr_, dadr_;  // each actuator's joint's qpos and dof address
  std::deque<Sample> in_flight_;
  Eigen::VectorXd held_;
  double next_sample_ = 0, last_time_ = 0;
  bool started_ = false;
};

}  // namespace baxter::sim
