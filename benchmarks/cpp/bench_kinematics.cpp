// Kinematics latency, single-threaded, Baxter's right arm from urdf/baxter_right_arm.urdf, with
// KDL's own solvers on the same chain as the in-run baseline. Prints JSON (times in microseconds):
//   fk_us / kdl_fk_us              tip pose (base -> right_hand), our SerialChain vs ChainFkSolverPos_recursive
//   fk_checked_us                  Arm::fk: with the length/finite checks and the 4x4 result
//   jacobian_us / kdl_jacobian_us  6x7 Jacobian, ours vs ChainJntToJacSolver
//   ik_phone_*                     IK of stylus_tip to stylus-down poses over the phone (0.1 mm / 1 mrad)
//                                  from the ready pose: median and p90 wall time per call, success rate
//   ik_random_start_*              IK of right_hand to random reachable poses from random starts
//   kdl_lma_*                      KDL's ChainIkSolverPos_LMA on the same phone targets and starts
// FK/Jacobian: thread CPU time over batches of calls (best of 5); IK: per-call steady-clock time.
// Usage: bench_kinematics [seconds_per_measurement=0.5] [ik_samples=2000]
#include <time.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "kinematics/arm.h"
#include "kinematics/kdl_reference.h"

using namespace baxter::kinematics;

namespace {

double cpu_now() {  // thread CPU seconds: honest when other processes share the cores
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Microseconds per call of body(n) (n calls), best of 5 batches lasting >= seconds/5 each.
template <class F>
double us_per_call(double seconds, F&& body) {
  long n = 1024;
  double best = 1e300;
  for (int rep = 0; rep < 5;) {
    const double t0 = cpu_now();
    body(n);
    const double dt = cpu_now() - t0;
    if (dt < seconds / 5) {
      n *= 2;
      continue;
    }
    best = std::min(best, 1e6 * dt / static_cast<double>(n));
    ++rep;
  }
  return best;
}

std::vector<Eigen::VectorXd> random_qs(const Arm& arm, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::VectorXd> out;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd q(arm.dof());
    for (int i = 0; i < arm.dof(); ++i) {
      q[i] = std::uniform_real_distribution<double>(arm.lower()[i], arm.upper()[i])(rng);
    }
    out.push_back(q);
  }
  return out;
}

// The phone workspace (as in tests/cpp/kinematics/test_ik.cpp): x 0.6-0.8, y -0.45..-0.2, z -0.2..0;
// stylus down, any yaw, <= 9 deg tilt.
std::vector<Eigen::Matrix4d> phone_targets(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Matrix4d> out;
  for (int k = 0; k < n; ++k) {
    const double yaw = (2 * u(rng) - 1) * M_PI, tilt = 0.15 * u(rng), dir = 2 * M_PI * u(rng);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() =
        (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(dir), std::sin(dir), 0)) *
         Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    T(0, 3) = 0.6 + 0.2 * u(rng);
    T(1, 3) = -0.45 + 0.25 * u(rng);
    T(2, 3) = -0.2 + 0.2 * u(rng);
    out.push_back(T);
  }
  return out;
}

struct Stats {
  double median_us, p90_us, success;
};

Stats summarize(std::vector<double> times, int ok) {
  std::sort(times.begin(), times.end());
  const std::size_t n = times.size();
  return {times[n / 2], times[(n * 9) / 10], static_cast<double>(ok) / static_cast<double>(n)};
}

template <class F>
Stats time_calls(int n, F&& call) {  // call(k) -> solved?
  std::vector<double> times;
  int ok = 0;
  for (int k = 0; k < n; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    ok += call(k) ? 1 : 0;
    times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0)
                        .count());
  }
  return summarize(times, ok);
}

double pos_gap(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return (a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm();
}
double rot_gap(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d R = a.topLeftCorner<3, 3>() * b.topLeftCorner<3, 3>().transpose();
  return rotation_log(R).norm();
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 0.5;
  const int ik_samples = argc > 2 ? std::atoi(argv[2]) : 2000;
  const std::string urdf = std::string(BAXTER_SOURCE_DIR) + "/urdf/baxter_right_arm.urdf";
  const Arm arm(urdf, "base", "right_hand");
  const Arm stylus(urdf, "base", "stylus_tip");
  KdlReference kdl(arm);
  const std::vector<Eigen::VectorXd> qs = random_qs(arm, 1024, 1);

  double sink = 0;
  const double fk_us = us_per_call(seconds, [&](long n) {
    for (long i = 0; i < n; ++i) sink += arm.fk_unchecked(qs[i & 1023].data()).p.x();
  });
  const double fk_checked_us = us_per_call(seconds, [&](long n) {
    for (long i = 0; i < n; ++i) sink += arm.fk(qs[i & 1023])(0, 3);
  });
  KDL::ChainFkSolverPos_recursive kdl_fk(arm.kdl_chain());
  KDL::ChainJntToJacSolver kdl_jac(arm.kdl_chain());
  std::vector<KDL::JntArray> kqs;
  for (const auto& q : qs) {
    KDL::JntArray k(7);
    k.data = q;
    kqs.push_back(k);
  }
  KDL::Frame frame;
  const double kdl_fk_us = us_per_call(seconds, [&](long n) {
    for (long i = 0; i < n; ++i) {
      kdl_fk.JntToCart(kqs[i & 1023], frame);
      sink += frame.p.x();
    }
  });
  Eigen::Matrix<double, 6, 7> J;
  Pose pose;
  const double jacobian_us = us_per_call(seconds, [&](long n) {
    for (long i = 0; i < n; ++i) {
      arm.chain().fk_jacobian(qs[i & 1023].data(), 7, arm.chain().tip_offset(), pose, J.data());
      sink += J(0, 0);
    }
  });
  KDL::Jacobian kj(7);
  const double kdl_jacobian_us = us_per_call(seconds, [&](long n) {
    for (long i = 0; i < n; ++i) {
      kdl_jac.JntToJac(kqs[i & 1023], kj);
      sink += kj(0, 0);
    }
  });

  // IK over the phone workspace from the ready pose, to 0.1 mm / 1 mrad.
  Eigen::VectorXd ready(7);
  ready << 0.0, -0.6, 0.0, 1.2, 0.0, 1.0, 0.0;
  const std::vector<Eigen::Matrix4d> phone = phone_targets(ik_samples, 2);
  IkOptions phone_tol;
  phone_tol.position_tolerance = 1e-4;
  phone_tol.rotation_tolerance = 1e-3;
  const Stats ik_phone = time_calls(ik_samples, [&](int k) {
    phone_tol.seed = static_cast<std::uint64_t>(k);
    return stylus.solve_ik(phone[k], ready, phone_tol).converged;
  });
  IkOptions tight;  // the default tolerances, 10 um / 0.1 mrad
  const Stats ik_phone_tight = time_calls(ik_samples, [&](int k) {
    tight.seed = static_cast<std::uint64_t>(k);
    return stylus.solve_ik(phone[k], ready, tight).converged;
  });
  // KDL's LMA on the same targets and start; its success is checked by FK (it ignores limits).
  const Arm stylus_arm(urdf, "base", "stylus_tip");
  KdlReference kdl_stylus(stylus_arm, 1e-4);
  Eigen::VectorXd q_kdl;
  const Stats kdl_phone = time_calls(ik_samples, [&](int k) {
    kdl_stylus.ik_lma(phone[k], ready, q_kdl);
    return pos_gap(stylus.fk(q_kdl), phone[k]) <= 1e-4 && rot_gap(stylus.fk(q_kdl), phone[k]) <= 1e-3;
  });
  int kdl_within_limits = 0;
  for (int k = 0; k < std::min(ik_samples, 500); ++k) {
    kdl_stylus.ik_lma(phone[k], ready, q_kdl);
    kdl_within_limits += ((q_kdl.array() >= arm.lower().array()).all() &&
                          (q_kdl.array() <= arm.upper().array()).all());
  }
  // Random reachable right_hand poses from random starts, default tolerances.
  const std::vector<Eigen::VectorXd> goals = random_qs(arm, ik_samples, 3);
  const std::vector<Eigen::VectorXd> starts = random_qs(arm, ik_samples, 4);
  std::vector<Eigen::Matrix4d> random_targets;
  for (const auto& g : goals) random_targets.push_back(arm.fk(g));
  IkOptions defaults;
  const Stats ik_random = time_calls(ik_samples, [&](int k) {
    defaults.seed = static_cast<std::uint64_t>(k);
    return arm.solve_ik(random_targets[k], starts[k], defaults).converged;
  });

  std::printf(
      "{\"fk_us\": %.4f, \"fk_checked_us\": %.4f, \"kdl_fk_us\": %.4f, \"fk_speedup_vs_kdl\": %.2f,\n"
      " \"jacobian_us\": %.4f, \"kdl_jacobian_us\": %.4f, \"jacobian_speedup_vs_kdl\": %.2f,\n"
      " \"ik_phone_median_us\": %.2f, \"ik_phone_p90_us\": %.2f, \"ik_phone_success\": %.4f,\n"
      " \"ik_phone_tight_median_us\": %.2f, \"ik_phone_tight_p90_us\": %.2f, "
      "\"ik_phone_tight_success\": %.4f,\n"
      " \"kdl_lma_phone_median_us\": %.2f, \"kdl_lma_phone_p90_us\": %.2f, "
      "\"kdl_lma_phone_success\": %.4f, \"kdl_lma_phone_within_limits\": %.4f,\n"
      " \"ik_speedup_vs_kdl_lma\": %.2f,\n"
      " \"ik_random_start_median_us\": %.2f, \"ik_random_start_p90_us\": %.2f, "
      "\"ik_random_start_success\": %.4f,\n"
      " \"ik_samples\": %d, \"checksum\": %.3e}\n",
      fk_us, fk_checked_us, kdl_fk_us, kdl_fk_us / fk_us, jacobian_us, kdl_jacobian_us,
      kdl_jacobian_us / jacobian_us, ik_phone.median_us, ik_phone.p90_us, ik_phone.success,
      ik_phone_tight.median_us, ik_phone_tight.p90_us, ik_phone_tight.success, kdl_phone.median_us,
      kdl_phone.p90_us, kdl_phone.success,
      static_cast<double>(kdl_within_limits) / std::min(ik_samples, 500),
      kdl_phone.median_us / ik_phone.median_us, ik_random.median_us, ik_random.p90_us,
      ik_random.success, ik_samples, sink);
  return 0;
}
