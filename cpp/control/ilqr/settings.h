// Settings of the iLQR solver: one plain struct, every default commented with why it is what it is.
#pragma once

#include <vector>

namespace baxter::control {

// How the finite-difference Jacobians are taken.
enum class FiniteDifferenceMode {
  kForward,  // n + 1 evaluations; error O(eps): what mujoco_mpc uses, good enough for iLQR.
  kCentral,  // 2n evaluations; error O(eps^2): the reference the forward mode is tested against.
};

struct FiniteDifferenceSettings {
  // Step for the perturbation. 1e-6 balances truncation (O(eps)) against round-off (O(1e-16/eps))
  // for states of order 1 in double precision.
  double epsilon = 1e-6;
  FiniteDifferenceMode mode = FiniteDifferenceMode::kForward;
};

// Where the Levenberg-Marquardt term mu is added in the backward pass.
enum class RegularizationType {
  kControl,  // Quu + mu I: the plain form; keeps the step in control space.
  kState,    // B^T (Vxx + mu I) B (Tassa 2012, eq. 10): penalises deviations from the nominal state,
             // so the gains stay sane where B is poorly conditioned.
};

struct IlqrSettings {
  // Upper bound on outer iterations (backward pass + line search). A swipe converges in at most
  // tens; a hundred leaves room without letting a pathological problem run for ever.
  int max_iterations = 100;
  // Stop when the relative cost decrease of an accepted step falls below this.
  double cost_tolerance = 1e-6;
  // Stop when the feed-forward step is this small relative to the controls (Tassa 2012's
  // "gradient" criterion: mean over knots of max_i |k_i| / (|u_i| + 1)).
  double gradient_tolerance = 1e-5;
  // Stop after this many consecutive iterations whose line search accepted no step (mu having been
  // raised after each). Through stiff contact the quadratic model can stop predicting while mu is
  // still far from mu_max, and every further failure costs a whole line search. 0: no limit.
  int max_rejected_line_searches = 0;

  // Levenberg-Marquardt regularization. mu starts at mu_initial; after a failed Cholesky or a rejected
  // line search it grows, after an accepted step it shrinks; below mu_min it snaps to 0 (Tassa 2012).
  RegularizationType regularization = RegularizationType::kState;
  double mu_initial = 0.0;     // 0: the first iteration is the exact Gauss-Newton (LQR) step.
  double mu_min = 1e-6;        // below this mu is treated as 0.
  double mu_max = 1e10;        // above this the problem is declared stuck; the best trajectory returns.
  double mu_factor = 1.6;      // delta_0 of Tassa 2012: the growth of the multiplicative schedule.

  // Backtracking line search: try these step sizes in order, accept the first whose actual cost
  // decrease is at least `min_improvement_ratio` times the decrease the quadratic model predicts.
  // Geometric 1, 1/2, ..., 2^-9 (ten rollouts at most) as in Tassa 2012. The steps are tried
  // `line_search_batch` at a time, rolled out in parallel on the solver's threads (mujoco_mpc's
  // parallel line search); of a batch's acceptable steps the one with the lowest cost wins. The
  // batch is a setting, not the thread count, so that the result does not depend on the threads.
  std::vector<double> line_search_steps = {1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625,
                                           0.0078125, 0.00390625, 0.001953125};
  int line_search_batch = 1;
  double min_improvement_ratio = 1e-4;
  // A rollout whose state leaves this infinity-norm ball is treated as diverged (rejected).
  double max_state_norm = 1e6;

  FiniteDifferenceSettings finite_difference;
  // Dynamics derivatives at every `derivative_skip`-th knot (and the last), linearly interpolated in
  // between (mujoco_mpc's ModelDerivatives can do the same, its `skip`) -- except across an interval
  // whose two ends differ by more than `derivative_interpolation_tolerance` (relative Frobenius norm of
  // A and of B), e.g. a contact made or broken, where every knot is differentiated. Along a swipe the
  // interpolation error is ~1e-5 away from contact changes and O(1) across them (measured,
  // benchmarks/RESULTS.md). 1 = every knot (exact).
  int derivative_skip = 1;
  double derivative_interpolation_tolerance = 1e-2;

  // Worker threads for the per-knot linearization and cost derivatives (this machine has 2 cores).
  int threads = 2;

  // Keep the controls of the initial rollout and of every accepted iterate in the result (for a
  // caller that validates the plan by a criterion the cost cannot see and may fall back).
  bool keep_iterates = false;
};

}  // namespace baxter::control
