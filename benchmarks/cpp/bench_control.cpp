// iLQR swipe benchmarks on the project's scene, from the viewing pose. Prints JSON:
//   linearize_us_per_knot_<mode>   one knot's (A, B), single thread (thread CPU time), over the 250
//                                  knots of a planned swipe (through contact):
//       transition_fd_chain6       mjd_transitionFD at each of the 6 substeps, chained (exact)
//       transition_fd_reuse1       one mjd_transitionFD reused for the 6 substeps (the planner's default)
//       transition_fd_central6     centred mjd_transitionFD, chained
//       generic_forward            hand-written forward difference of the whole knot (baseline)
//       generic_central            hand-written central difference of the whole knot
//   linearize_250_ms_<threads>t_<mode>   wall time of all 250 knots on the solver's thread pool, on the
//                                  planner's model (contacts pruned to the stylus and the phone);
//                                  ..._full_model: the same on the world's model (every contact)
//   cold_<threads>t_*              a full plan (IK seed + iLQR + validation): wall s, iterations, ms an
//                                  iteration (iLQR wall time / backward passes), phase split
//   warm_same_state_*              re-solve from the same state seeded with the cold solution
//   warm_perturbed_state_*         re-solve after the arm moved 0.005 rad on every joint
//   rollout_250_ms_{gated,ungated} one 250-knot rollout of the swipe with and without the contact
//                                  gate (thread CPU time; both reproduce the nominal bit for bit)
//   all4_*                         cold solves of the four directions (2 threads): mean / max wall s,
//                                  ms an iteration (and its split), iterations, with the planner's settings;
//                                  all4_no_gate_no_skip_*: the same without the contact gate and with
//                                  every knot differentiated; all4_plain_*: also on the world's model
//                                  (every contact), six line-search steps and no stall limit -- the
//                                  plain iLQR the ratios compare against
// Usage: bench_control [repeats=1]
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "control/mujoco/planning_model.h"
#include "control/swipe/planner.h"
#include "control/ilqr/thread_pool.h"
#include "sim/world.h"

using namespace baxter::control;
namespace game = baxter::game;

namespace {

double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const BoardRect kBoard{40, 400, 600, 960};  // display.LAYOUT's board, as the World configures it

void put(std::map<std::string, double>& out, const std::string& k, double v) { out[k] = v; }

void solve_figures(std::map<std::string, double>& out, const std::string& prefix, const SwipePlan& p) {
  const auto& d = p.ilqr.diagnostics;
  put(out, prefix + "_s", p.solve_s);
  put(out, prefix + "_iterations", d.iterations);
  put(out, prefix + "_accepted_iterations", d.accepted_iterations);
  put(out, prefix + "_ms_per_iteration", d.iterations ? 1e3 * d.time_total_s / d.iterations : 0);
  put(out, prefix + "_linearize_s", d.time_linearize_s);
  put(out, prefix + "_forward_s", d.time_forward_s);
  put(out, prefix + "_backward_s", d.time_backward_s);
  put(out, prefix + "_cost_final", p.ilqr.final_cost());
  put(out, prefix + "_intended", p.touch_check.intended(static_cast<int>(p.reference.direction), 5.0));
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 1;
  const std::string scene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";
  baxter::sim::World world(scene);
  world.set_qpos(baxter::sim::viewing_qpos());
  std::map<std::string, double> out;

  // A planned swipe gives the nominal trajectory (through contact) to linearize along.
  SwipePlannerSettings base;
  base.touchscreen = world.touchscreen().config();
  SwipePlan nominal;
  {
    SwipePlanner planner(world.model(), base);
    nominal = planner.plan(world.data(), game::kLeft, kBoard, world.screen_frame());
  }
  const int N = static_cast<int>(nominal.ilqr.u.size());

  struct Mode {
    const char* name;
    bool transition;
    int linearized;
    FiniteDifferenceMode fd;
  };
  const Mode modes[] = {{"transition_fd_chain6", true, 6, FiniteDifferenceMode::kForward},
                        {"transition_fd_reuse1", true, 1, FiniteDifferenceMode::kForward},
                        {"transition_fd_central6", true, 6, FiniteDifferenceMode::kCentral},
                        {"generic_forward", false, 6, FiniteDifferenceMode::kForward},
                        {"generic_central", false, 6, FiniteDifferenceMode::kCentral}};
  const baxter::control::ModelPtr planning = make_planning_model(world.model(), base.collision_bodies);
  for (const Mode& mode : modes) {
    MujocoDynamicsSettings ds;
    ds.use_transition_fd = mode.transition;
    ds.linearized_substeps = mode.linearized;
    MujocoDynamics dyn(planning.get(), 2, ds);
    MujocoDynamics dyn_full(world.model(), 2, ds);
    FiniteDifferenceSettings fd;
    fd.mode = mode.fd;
    Eigen::MatrixXd A, B;
    double best = 1e30;
    for (int r = 0; r < repeats; ++r) {
      const double t0 = cpu_now();
      for (int t = 0; t < N; ++t) dyn.linearize(nominal.ilqr.x[t], nominal.ilqr.u[t], fd, A, B, 0);
      best = std::min(best, (cpu_now() - t0) / N);
    }
    put(out, std::string("linearize_us_per_knot_") + mode.name, 1e6 * best);
    if (mode.fd == FiniteDifferenceMode::kForward && mode.transition) {
      for (int threads : {1, 2}) {
        ThreadPool pool(threads);
        std::vector<Eigen::MatrixXd> As(N), Bs(N);
        for (const MujocoDynamics* d : {&dyn, &dyn_full}) {
          double wall = 1e30;
          for (int r = 0; r < repeats; ++r) {
            const double t0 = wall_now();
            pool.parallel_for(N, [&](int t, int w) { d->linearize(nominal.ilqr.x[t], nominal.ilqr.u[t], fd, As[t], Bs[t], w); });
            wall = std::min(wall, wall_now() - t0);
          }
          put(out, "linearize_250_ms_" + std::to_string(threads) + "t_" + mode.name + (d == &dyn ? "" : "_full_model"),
              1e3 * wall);
        }
      }
    }
  }
  put(out, "speedup_reuse1_vs_generic_forward",
      out["linearize_us_per_knot_generic_forward"] / out["linearize_us_per_knot_transition_fd_reuse1"]);
  put(out, "speedup_chain6_vs_generic_forward",
      out["linearize_us_per_knot_generic_forward"] / out["linearize_us_per_knot_transition_fd_chain6"]);

  // Cold solves with 1 and 2 threads, then warm re-solves (2 threads).
  for (int threads : {1, 2}) {
    SwipePlannerSettings s = base;
    s.ilqr.threads = threads;
    SwipePlanner planner(world.model(), s);
    world.set_qpos(baxter::sim::viewing_qpos());
    const SwipePlan cold = planner.plan(world.data(), game::kLeft, kBoard, world.screen_frame());
    solve_figures(out, "cold_" + std::to_string(threads) + "t", cold);
    if (threads == 2) {
      const SwipePlan same = planner.replan(world.data(), cold, 0);
      solve_figures(out, "warm_same_state", same);
      Eigen::VectorXd q = baxter::sim::viewing_qpos();
      q.array() += 0.005;
      world.set_qpos(q);
      const SwipePlan moved = planner.replan(world.data(), cold, 0);
      solve_figures(out, "warm_perturbed_state", moved);
      world.set_qpos(baxter::sim::viewing_qpos());
    }
  }
  // One 250-knot rollout of the nominal swipe (through contact) with and without the contact gate:
  // the same states bit for bit, measured in the same run.
  {
    MujocoDynamicsSettings gated, ungated;
    ungated.gate_contacts = false;
    MujocoDynamics with(planning.get(), 1, gated), without(planning.get(), 1, ungated);
    for (const MujocoDynamics* d : {&with, &without}) {
      double best = 1e30;
      bool same = true;
      for (int r = 0; r < 3 * repeats; ++r) {
        Eigen::VectorXd x = nominal.ilqr.x[0], next;
        const double t0 = cpu_now();
        for (int t = 0; t < N; ++t) {
          d->step(x, nominal.ilqr.u[t], next, 0);
          x.swap(next);
        }
        best = std::min(best, cpu_now() - t0);
        same = same && x == nominal.ilqr.x[N];
      }
      const std::string name = d == &with ? "rollout_250_ms_gated" : "rollout_250_ms_ungated";
      put(out, name, 1e3 * best);
      put(out, name + "_reproduces_nominal", same ? 1 : 0);
    }
    put(out, "rollout_gated_step_fraction", static_cast<double>(with.gated_steps(0)) / with.steps(0));
    put(out, "rollout_pairs_only_step_fraction", static_cast<double>(with.pairs_only_steps(0)) / with.steps(0));
    put(out, "rollout_speedup_gated", out["rollout_250_ms_ungated"] / out["rollout_250_ms_gated"]);
  }

  // The four directions with the planner's settings, without the contact gate and the derivative skip,
  // and with the plain iLQR (also the world's model, six line-search steps, no stall limit).
  // Each direction's solve is repeated `repeats` times; the fastest counts (the iterations are the
  // same every time).
  SwipePlannerSettings no_gate_no_skip = base;
  no_gate_no_skip.dynamics.gate_contacts = false;
  no_gate_no_skip.ilqr.derivative_skip = 1;
  SwipePlannerSettings plain = no_gate_no_skip;
  plain.collision_bodies.clear();
  plain.ilqr.line_search_steps = {1.0, 0.5, 0.25, 0.1, 0.03, 0.01};
  plain.ilqr.max_rejected_line_searches = 0;
  for (const auto& [name, settings] :
       {std::pair<std::string, SwipePlannerSettings>{"all4", base},
        std::pair<std::string, SwipePlannerSettings>{"all4_no_gate_no_skip", no_gate_no_skip},
        std::pair<std::string, SwipePlannerSettings>{"all4_plain", plain}}) {
    SwipePlanner planner(world.model(), settings);
    double sum = 0, worst = 0, iters = 0, ilqr_s = 0, lin = 0, cost = 0, bwd = 0, fwd = 0;
    int intended = 0;
    for (int d = 0; d < 4; ++d) {
      SwipePlan best;
      for (int r = 0; r < repeats; ++r) {
        world.set_qpos(baxter::sim::viewing_qpos());
        SwipePlan p = planner.plan(world.data(), static_cast<game::Direction>(d), kBoard, world.screen_frame());
        if (r == 0 || p.ilqr.diagnostics.time_total_s < best.ilqr.diagnostics.time_total_s) best = std::move(p);
      }
      const auto& dg = best.ilqr.diagnostics;
      sum += best.solve_s;
      worst = std::max(worst, best.solve_s);
      iters += dg.iterations;
      ilqr_s += dg.time_total_s;
      lin += dg.time_linearize_s;
      cost += dg.time_cost_derivatives_s;
      bwd += dg.time_backward_s;
      fwd += dg.time_forward_s;
      intended += best.touch_check.intended(d, 5.0) ? 1 : 0;
    }
    put(out, name + "_mean_s", sum / 4);
    put(out, name + "_max_s", worst);
    put(out, name + "_iterations_mean", iters / 4);
    put(out, name + "_ms_per_iteration", 1e3 * ilqr_s / iters);
    put(out, name + "_ms_per_iteration_linearize", 1e3 * lin / iters);
    put(out, name + "_ms_per_iteration_cost_derivatives", 1e3 * cost / iters);
    put(out, name + "_ms_per_iteration_backward", 1e3 * bwd / iters);
    put(out, name + "_ms_per_iteration_forward", 1e3 * fwd / iters);
    put(out, name + "_intended", intended);
  }
  put(out, "all4_speedup_vs_plain", out["all4_plain_mean_s"] / out["all4_mean_s"]);
  put(out, "all4_iteration_speedup_vs_no_gate_no_skip",
      out["all4_no_gate_no_skip_ms_per_iteration"] / out["all4_ms_per_iteration"]);
  put(out, "cold_speedup_2t_vs_1t", out["cold_1t_s"] / out["cold_2t_s"]);
  put(out, "iteration_speedup_2t_vs_1t", out["cold_1t_ms_per_iteration"] / out["cold_2t_ms_per_iteration"]);

  std::printf("{\n");
  size_t i = 0;
  for (const auto& [k, v] : out) std::printf("  \"%s\": %.6g%s\n", k.c_str(), v, ++i < out.size() ? "," : "");
  std::printf("}\n");
  return 0;
}
