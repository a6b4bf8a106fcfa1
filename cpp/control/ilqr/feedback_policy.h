// The iLQR's time-varying affine feedback law around a nominal trajectory (x_bar, u_bar):
//   u_t = u_bar_t + K_t (x_t - x_bar_t)               executing a plan
//   u_t = u_bar_t + a k_t + K_t (x_t - x_bar_t)       the line search: step a along the feed-forward k
// One definition for the solver's forward pass and for whoever executes its plans.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace baxter::control {

class FeedbackPolicy {
 public:
  // Keeps references: the vectors must outlive the policy. x_bar has N or N + 1 states, u_bar and K
  // N entries; std::invalid_argument otherwise.
  FeedbackPolicy(const std::vector<Eigen::VectorXd>& x_bar, const std::vector<Eigen::VectorXd>& u_bar,
                 const std::vector<Eigen::MatrixXd>& K);
  // With the feed-forward steps k (N of them) scaled by `step`.
  FeedbackPolicy(const std::vector<Eigen::VectorXd>& x_bar, const std::vector<Eigen::VectorXd>& u_bar,
                 const std::vector<Eigen::MatrixXd>& K, const std::vector<Eigen::VectorXd>& k, double step);

  int horizon() const { return static_cast<int>(u_bar_.size()); }
  const Eigen::VectorXd& initial_state() const { return x_bar_.front(); }

  // The control at knot t (0 <= t < horizon()) in state x.
  void control(int t, const Eigen::VectorXd& x, Eigen::VectorXd& u) const {
    if (k_) {
      u = u_bar_[t] + step_ * (*k_)[t] + K_[t] * (x - x_bar_[t]);
    } else {
      u = u_bar_[t] + K_[t] * (x - x_bar_[t]);
    }
  }

 private:
  const std::vector<Eigen::VectorXd>& x_bar_;
  const std::vector<Eigen::VectorXd>& u_bar_;
  const std::vector<Eigen::MatrixXd>& K_;
  const std::vector<Eigen::VectorXd>* k_ = nullptr;
  double step_ = 0;
};

}  // namespace baxter::control
