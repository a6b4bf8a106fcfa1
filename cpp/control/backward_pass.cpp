#include "control/backward_pass.h"

namespace baxter::control {

bool backward_pass(const LinearQuadraticModel& model, double mu, RegularizationType regularization,
                   BackwardPassResult& out) {
  const int N = static_cast<int>(model.A.size());
  out.k.resize(N);
  out.K.resize(N);
  out.expected_linear = 0;
  out.expected_quadratic = 0;
  out.failed_at = -1;

  Eigen::VectorXd Vx = model.terminal_lx;
  Eigen::MatrixXd Vxx = model.terminal_lxx;
  Eigen::LLT<Eigen::MatrixXd> llt;
  for (int t = N - 1; t >= 0; --t) {
    const Eigen::MatrixXd& A = model.A[t];
    const Eigen::MatrixXd& B = model.B[t];
    const CostDerivatives& l = model.cost[t];

    const Eigen::VectorXd Qx = l.lx + A.transpose() * Vx;
    const Eigen::VectorXd Qu = l.lu + B.transpose() * Vx;
    const Eigen::MatrixXd VxxA = Vxx * A;
    const Eigen::MatrixXd VxxB = Vxx * B;
    const Eigen::MatrixXd Qxx = l.lxx + A.transpose() * VxxA;
    const Eigen::MatrixXd Quu = l.luu + B.transpose() * VxxB;
    const Eigen::MatrixXd Qux = l.lux + B.transpose() * VxxA;

    // Regularized copies decide the step; the unregularized Q terms update the value function
    // (Tassa 2012, eq. 11), so mu changes the step, not the model.
    Eigen::MatrixXd Quu_reg = Quu;
    Eigen::MatrixXd Qux_reg = Qux;
    if (mu > 0) {
      if (regularization == RegularizationType::kState) {
        Quu_reg.noalias() += mu * B.transpose() * B;
        Qux_reg.noalias() += mu * B.transpose() * A;
      } else {
        Quu_reg.diagonal().array() += mu;
      }
    }
    llt.compute(0.5 * (Quu_reg + Quu_reg.transpose()));
    if (llt.info() != Eigen::Success || !Quu_reg.allFinite()) {
      out.failed_at = t;
      return false;
    }
    // A positive diagonal of L is needed too: LLT "succeeds" on some singular matrices.
    const Eigen::VectorXd diag = llt.matrixLLT().diagonal();
    if ((diag.array() <= 1e-12 * (1.0 + Quu_reg.diagonal().cwiseAbs().maxCoeff())).any()) {
      out.failed_at = t;
      return false;
    }
    Eigen::VectorXd& k = out.k[t];
    Eigen::MatrixXd& K = out.K[t];
    k = -llt.solve(Qu);
    K = -llt.solve(Qux_reg);

    out.expected_linear += k.dot(Qu);
    out.expected_quadratic += 0.5 * k.dot(Quu * k);

    Vx = Qx + K.transpose() * (Quu * k) + K.transpose() * Qu + Qux.transpose() * k;
    Vxx = Qxx + K.transpose() * Quu * K + K.transpose() * Qux + Qux.transpose() * K;
    Vxx = 0.5 * (Vxx + Vxx.transpose()).eval();
  }
  return true;
}

}  // namespace baxter::control
