#include "sim/joint_loop.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/seeded_noise.h"

namespace baxter::sim {
namespace {
// Times within this of each other are the same instant (the physics clock adds 2 ms a step).
constexpr double kSameInstant = 1e-9;
}  // namespace

void JointLoop::configure(const mjModel* m, const JointLoopConfig& c) {
  auto check = [](double v, const char* what) {
    if (!std::isfinite(v) || v < 0) {
      throw std::invalid_argument(std::string("joint loop: ") + what + " must be finite and >= 0, got " +
                                  std::to_string(v));
    }
  };
  check(c.command_hz, "command_hz");
  check(c.latency_s, "latency_s");
  check(c.backlash_rad, "backlash_rad");
  check(c.encoder_noise_rad, "encoder_noise_rad");
  qadr_.assign(m->nu, 0);
  dadr_.assign(m->nu, 0);
  for (int i = 0; i < m->nu; ++i) {
    if (m->actuator_trntype[i] != mjTRN_JOINT) {
      throw std::invalid_argument("joint loop: actuator " + std::to_string(i) + " does not drive a joint");
    }
    const int j = m->actuator_trnid[2 * i];
    qadr_[i] = m->jnt_qposadr[j];
    dadr_[i] = m->jnt_dofadr[j];
  }
  config_ = c;
  started_ = false;
  in_flight_.clear();
}

void JointLoop::reset(const double* command, double time) {
  held_ = Eigen::Map<const Eigen::VectorXd>(command, static_cast<Eigen::Index>(qadr_.size()));
  in_flight_.clear();
  next_sample_ = time;
  last_time_ = time;
  started_ = true;
}

void JointLoop::servo_targets(const mjModel* m, const mjData* d, double time, double* target) {
  const int nu = m->nu;
  if (!started_ || time < last_time_ - kSameInstant) reset(d->ctrl, time);
  last_time_ = time;
  if (time >= next_sample_ - kSameInstant) {
    in_flight_.push_back({time + config_.latency_s, Eigen::Map<const Eigen::VectorXd>(d->ctrl, nu)});
    const double period = config_.command_hz > 0 ? 1.0 / config_.command_hz : 0.0;
    next_sample_ += period;
    if (next_sample_ <= time + kSameInstant) next_sample_ = time + period;  // every step, or after a pause
  }
  while (!in_flight_.empty() && in_flight_.front().arrival <= time + kSameInstant) {
    held_ = in_flight_.front().command;
    in_flight_.pop_front();
  }
  const double half = 0.5 * config_.backlash_rad;
  for (int i = 0; i < nu; ++i) {
    if (half <= 0) {
      target[i] = held_[i];
      continue;
    }
    // Dead band: the servo acts on its error beyond +-half only (force = kp (target - q) - kv qdot).
    const double q = d->qpos[qadr_[i]], e = held_[i] - q;
    target[i] = q + (e > half ? e - half : e < -half ? e + half : 0.0);
  }
}

void JointLoop::read(const mjModel* m, const mjData* d, std::uint64_t step, Eigen::VectorXd* qpos,
                     Eigen::VectorXd* qvel) const {
  *qpos = Eigen::Map<const Eigen::VectorXd>(d->qpos, m->nq);
  *qvel = Eigen::Map<const Eigen::VectorXd>(d->qvel, m->nv);
  const double sigma = config_.encoder_noise_rad;
  if (sigma <= 0) return;
  // The velocity Baxter reports is its position readings differenced over a command period.
  const double period = config_.command_hz > 0 ? 1.0 / config_.command_hz : m->opt.timestep;
  const double sigma_v = std::sqrt(2.0) * sigma / period;
  for (std::size_t i = 0; i < qadr_.size(); ++i) {
    (*qpos)[qadr_[i]] += sigma * SeededNoise::normal_at(config_.seed, step, 2 * i);
    (*qvel)[dadr_[i]] += sigma_v * SeededNoise::normal_at(config_.seed, step, 2 * i + 1);
  }
}

}  // namespace baxter::sim
