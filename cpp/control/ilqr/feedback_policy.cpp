#include "control/ilqr/feedback_policy.h"

#include <stdexcept>
#include <string>

namespace baxter::control {

FeedbackPolicy::FeedbackPolicy(const std::vector<Eigen::VectorXd>& x_bar, const std::vector<Eigen::VectorXd>& u_bar,
                               const std::vector<Eigen::MatrixXd>& K)
    : x_bar_(x_bar), u_bar_(u_bar), K_(K) {
  const size_t N = u_bar.size();
  if (N == 0 || K.size() != N || (x_bar.size() != N && x_bar.size() != N + 1)) {
    throw std::invalid_argument("FeedbackPolicy: need N controls, N gains and N or N + 1 states; got " +
                                std::to_string(u_bar.size()) + ", " + std::to_string(K.size()) + " and " +
                                std::to_string(x_bar.size()));
  }
}

FeedbackPolicy::FeedbackPolicy(const std::vector<Eigen::VectorXd>& x_bar, const std::vector<Eigen::VectorXd>& u_bar,
                               const std::vector<Eigen::MatrixXd>& K, const std::vector<Eigen::VectorXd>& k,
                               double step)
    : FeedbackPolicy(x_bar, u_bar, K) {
  if (k.size() != u_bar.size()) {
    throw std::invalid_argument("FeedbackPolicy: " + std::to_string(k.size()) + " feed-forward steps for " +
                                std::to_string(u_bar.size()) + " controls");
  }
  k_ = &k;
  step_ = step;
}

}  // namespace baxter::control
