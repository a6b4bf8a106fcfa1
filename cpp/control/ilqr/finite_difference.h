// Finite-difference Jacobian of a vector function, forward or central, into preallocated storage.
#pragma once

#include <Eigen/Dense>
#include <functional>

#include "control/ilqr/settings.h"

namespace baxter::control {

// f(x, out) evaluates the function at x into out (sized by the caller); returns false on failure.
using VectorFunction = std::function<bool(const Eigen::VectorXd&, Eigen::VectorXd&)>;

// J (rows = f's size, cols = x.size()) = d f / d x at x. `fx` must hold f(x) already (forward mode
// reuses it). Returns false if any evaluation failed or produced a non-finite value.
bool finite_difference_jacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                                const Eigen::VectorXd& fx, const FiniteDifferenceSettings& settings,
                                Eigen::MatrixXd& J);

}  // namespace baxter::control
