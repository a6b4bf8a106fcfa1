#include "control/ilqr/backward_pass.h"

#include <memory>

namespace baxter::control {
namespace {

// Scratch preallocated per thread, so that the recursion's loop (250 knots an iteration) allocates
// nothing. Measured on the swipe it made no difference in time (2.8 ms a pass either way): the
// 21 x 21 products dominate.
struct Workspace {
  Eigen::VectorXd Vx, Qx, Qu, Quu_k, diag;
  Eigen::MatrixXd Vxx, VxxA, VxxB, Qxx, Quu, Qux, Quu_reg, Qux_reg, KtQuu, tmp;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Workspace(int nx, int nu)
      : Vx(nx), Qx(nx), Qu(nu), Quu_k(nu), diag(nu), Vxx(nx, nx), VxxA(nx, nx), VxxB(nx, nu), Qxx(nx, nx),
        Quu(nu, nu), Qux(nu, nx), Quu_reg(nu, nu), Qux_reg(nu, nx), KtQuu(nx, nu), tmp(nx, nx), llt(nu) {}
};

}  // namespace

bool backward_pass(const LinearQuadraticModel& model, double mu, RegularizationType regularization,
                   BackwardPassResult& out) {
  const int N = static_cast<int>(model.A.size());
  out.k.resize(N);
  out.K.resize(N);
  out.expected_linear = 0;
  out.expected_quadratic = 0;
  out.failed_at = -1;
  if (N == 0) return true;
  const int nx = static_cast<int>(model.A[0].rows()), nu = static_cast<int>(model.B[0].cols());
  thread_local std::unique_ptr<Workspace> cached;
  if (!cached || cached->Vx.size() != nx || cached->Qu.size() != nu) cached = std::make_unique<Workspace>(nx, nu);
  Workspace& w = *cached;

  w.Vx = model.terminal_lx;
  w.Vxx = model.terminal_lxx;
  for (int t = N - 1; t >= 0; --t) {
    const Eigen::MatrixXd& A = model.A[t];
    const Eigen::MatrixXd& B = model.B[t];
    const CostDerivatives& l = model.cost[t];

    w.Qx = l.lx;
    w.Qx.noalias() += A.transpose() * w.Vx;
    w.Qu = l.lu;
    w.Qu.noalias() += B.transpose() * w.Vx;
    w.VxxA.noalias() = w.Vxx * A;
    w.VxxB.noalias() = w.Vxx * B;
    w.Qxx = l.lxx;
    w.Qxx.noalias() += A.transpose() * w.VxxA;
    w.Quu = l.luu;
    w.Quu.noalias() += B.transpose() * w.VxxB;
    w.Qux = l.lux;
    w.Qux.noalias() += B.transpose() * w.VxxA;

    // Regularized copies decide the step; the unregularized Q terms update the value function
    // (Tassa 2012, eq. 11), so mu changes the step, not the model.
    w.Quu_reg = w.Quu;
    w.Qux_reg = w.Qux;
    if (mu > 0) {
      if (regularization == RegularizationType::kState) {
        w.Quu_reg.noalias() += mu * B.transpose() * B;
        w.Qux_reg.noalias() += mu * B.transpose() * A;
      } else {
        w.Quu_reg.diagonal().array() += mu;
      }
    }
    w.Quu_reg = 0.5 * (w.Quu_reg + w.Quu_reg.transpose()).eval();
    w.llt.compute(w.Quu_reg);
    if (w.llt.info() != Eigen::Success || !w.Quu_reg.allFinite()) {
      out.failed_at = t;
      return false;
    }
    // A positive diagonal of L is needed too: LLT "succeeds" on some singular matrices.
    w.diag = w.llt.matrixLLT().diagonal();
    if ((w.diag.array() <= 1e-12 * (1.0 + w.Quu_reg.diagonal().cwiseAbs().maxCoeff())).any()) {
      out.failed_at = t;
      return false;
    }
    Eigen::VectorXd& k = out.k[t];
    Eigen::MatrixXd& K = out.K[t];
    k = -w.llt.solve(w.Qu);
    K = -w.llt.solve(w.Qux_reg);

    w.Quu_k.noalias() = w.Quu * k;
    out.expected_linear += k.dot(w.Qu);
    out.expected_quadratic += 0.5 * k.dot(w.Quu_k);

    // V_x = Q_x + K^T Quu k + K^T Q_u + Qux^T k
    w.Vx = w.Qx;
    w.Vx.noalias() += K.transpose() * w.Quu_k;
    w.Vx.noalias() += K.transpose() * w.Qu;
    w.Vx.noalias() += w.Qux.transpose() * k;
    // V_xx = Q_xx + K^T Quu K + K^T Qux + Qux^T K, symmetrized
    w.KtQuu.noalias() = K.transpose() * w.Quu;
    w.tmp = w.Qxx;
    w.tmp.noalias() += w.KtQuu * K;
    w.tmp.noalias() += K.transpose() * w.Qux;
    w.tmp.noalias() += w.Qux.transpose() * K;
    w.Vxx = 0.5 * (w.tmp + w.tmp.transpose());
  }
  return true;
}

}  // namespace baxter::control
