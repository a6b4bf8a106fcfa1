// Bindings of cpp/kinematics/: baxter2048._core.kinematics.Arm (numpy in, numpy out) and
// KdlReference (KDL's own solvers, the benchmarks' baseline). Python's baxter2048.kinematics.Arm
// subclasses Arm to resolve the default URDF.
#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "common.h"
#include "kinematics/arm.h"
#include "kinematics/kdl_reference.h"

namespace {

using baxter::kinematics::Arm;
using baxter::kinematics::IkOptions;
using baxter::kinematics::IkResult;
using baxter::kinematics::KdlReference;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A 1-D float array of the arm's dof, as an Eigen view (no copy).
Eigen::Map<const Eigen::VectorXd> joint_vector(const Array& q, int dof, const char* what) {
  if (q.ndim() != 1 || q.shape(0) != dof) {
    std::string shape;
    for (py::ssize_t i = 0; i < q.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(q.shape(i));
    throw std::invalid_argument(std::string(what) + " must have shape (" + std::to_string(dof) +
                                ",), got shape (" + shape + (q.ndim() == 1 ? ",)" : ")") +
                                ": expected length " + std::to_string(dof));
  }
  return Eigen::Map<const Eigen::VectorXd>(q.data(), dof);
}

Eigen::Matrix4d pose_matrix(const Array& pose, const char* what) {
  if (pose.ndim() != 2 || pose.shape(0) != 4 || pose.shape(1) != 4) {
    throw std::invalid_argument(std::string(what) + " must be a 4x4 homogeneous transform");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = pose.at(r, c);
  }
  return m;
}

py::array_t<double> to_numpy(const Eigen::MatrixXd& m) {
  py::array_t<double> out({m.rows(), m.cols()});
  auto v = out.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) v(r, c) = m(r, c);
  }
  return out;
}

py::array_t<double> to_numpy(const Eigen::Matrix4d& m) {
  py::array_t<double> out({4, 4});
  double* d = out.mutable_data();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) d[4 * r + c] = m(r, c);
  }
  return out;
}

py::array_t<double> to_numpy(const Eigen::VectorXd& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

}  // namespace

void bind_kinematics(py::module_& m) {

  py::class_<IkResult>(m, "IkResult", "Outcome of Arm.solve_ik")
      .def_property_readonly("q", [](const IkResult& r) { return to_numpy(r.q); })
      .def_readonly("converged", &IkResult::converged)
      .def_readonly("position_error", &IkResult::position_error, "m")
      .def_readonly("rotation_error", &IkResult::rotation_error, "rad")
      .def_readonly("iterations", &IkResult::iterations)
      .def_readonly("restarts", &IkResult::restarts)
      .def("__repr__", [](const IkResult& r) {
        return "IkResult(converged=" + std::string(r.converged ? "True" : "False") +
               ", position_error=" + std::to_string(r.position_error) +
               ", rotation_error=" + std::to_string(r.rotation_error) +
               ", iterations=" + std::to_string(r.iterations) +
               ", restarts=" + std::to_string(r.restarts) + ")";
      });

  py::class_<Arm>(m, "Arm", py::dynamic_attr(),
                  "A serial chain base->tip of a URDF: FK, Jacobian, IK, limits")
      .def(py::init<const std::string&, const std::string&, const std::string&>(),
           py::arg("urdf_path"), py::arg("base") = "base", py::arg("tip") = "right_hand")
      .def_static("from_urdf_string", &Arm::from_urdf_string, py::arg("xml"),
                  py::arg("source") = "<string>", py::arg("base") = "base",
                  py::arg("tip") = "right_hand")
      .def_property_readonly("source", &Arm::source)
      .def_property_readonly("base", &Arm::base)
      .def_property_readonly("tip", &Arm::tip)
      .def_property_readonly("dof", &Arm::dof)
      .def_property_readonly("joint_names", &Arm::joint_names)
      .def_property_readonly("frame_names", &Arm::frame_names)
      .def_property_readonly("lower", [](const Arm& a) { return to_numpy(a.lower()); })
      .def_property_readonly("upper", [](const Arm& a) { return to_numpy(a.upper()); })
      .def_property_readonly("velocity_limits",
                             [](const Arm& a) { return to_numpy(a.velocity_limits()); })
      .def_property_readonly("effort_limits",
                             [](const Arm& a) { return to_numpy(a.effort_limits()); })
      .def_property_readonly("damping", [](const Arm& a) { return to_numpy(a.damping()); })
      .def(
          "fk",
          [](const Arm& a, const Array& q) {
            return to_numpy(a.fk(joint_vector(q, a.dof(), "joint vector q")));
          },
          py::arg("q"), "4x4 pose of the tip in the base frame")
      .def(
          "fk_frame",
          [](const Arm& a, const Array& q, const std::string& frame) {
            return to_numpy(a.fk_frame(joint_vector(q, a.dof(), "joint vector q"), frame));
          },
          py::arg("q"), py::arg("frame"), "4x4 pose of any frame of frame_names in the base frame")
      .def(
          "jacobian",
          [](const Arm& a, const Array& q) {
            return to_numpy(a.jacobian(joint_vector(q, a.dof(), "joint vector q")));
          },
          py::arg("q"), "6 x dof geometric Jacobian of the tip (rows vx vy vz wx wy wz)")
      .def(
          "jacobian_frame",
          [](const Arm& a, const Array& q, const std::string& frame) {
            return to_numpy(a.jacobian_frame(joint_vector(q, a.dof(), "joint vector q"), frame));
          },
          py::arg("q"), py::arg("frame"))
      .def(
          "fk_batch",
          [](const Arm& a, const Array& qs, const std::string& frame) {
            if (qs.ndim() != 2 || qs.shape(1) != a.dof()) {
              throw std::invalid_argument("joint vectors must have shape (N, " +
                                          std::to_string(a.dof()) + ")");
            }
            const py::ssize_t n = qs.shape(0);
            py::array_t<double> out({n, py::ssize_t(4), py::ssize_t(4)});
            double* d = out.mutable_data();
            const double* q = qs.data();
            const int dof = a.dof();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const Eigen::Map<const Eigen::VectorXd> qi(q + i * dof, dof);
                const Eigen::Matrix4d T = frame.empty() ? a.fk(qi) : a.fk_frame(qi, frame);
                for (int r = 0; r < 4; ++r) {
                  for (int c = 0; c < 4; ++c) d[16 * i + 4 * r + c] = T(r, c);
                }
              }
            }
            return out;
          },
          py::arg("qs"), py::arg("frame") = "",
          "N x 4 x 4 poses of the tip (or of `frame`) at N joint vectors")
      .def(
          "solve_ik",
          [](const Arm& a, const Array& pose, const Array& q0, double position_tolerance,
             double rotation_tolerance, double orientation_weight, int max_iterations,
             int max_restarts, std::uint64_t seed) {
            const Eigen::Matrix4d target = pose_matrix(pose, "IK target pose");
            const Eigen::VectorXd start = joint_vector(q0, a.dof(), "IK start q0");
            IkOptions o;
            o.position_tolerance = position_tolerance;
            o.rotation_tolerance = rotation_tolerance;
            o.orientation_weight = orientation_weight;
            o.max_iterations = max_iterations;
            o.max_restarts = max_restarts;
            o.seed = seed;
            py::gil_scoped_release release;
            return a.solve_ik(target, start, o);
          },
          py::arg("pose"), py::arg("q0"), py::arg("position_tolerance") = 1e-5,
          py::arg("rotation_tolerance") = 1e-4, py::arg("orientation_weight") = 0.2,
          py::arg("max_iterations") = 100, py::arg("max_restarts") = 40, py::arg("seed") = 0)
      .def(
          "describe_failure",
          [](const Arm& a, const Array& pose, const IkResult& r, double position_tolerance,
             double rotation_tolerance) {
            IkOptions o;
            o.position_tolerance = position_tolerance;
            o.rotation_tolerance = rotation_tolerance;
            return a.describe_failure(pose_matrix(pose, "IK target pose"), r, o);
          },
          py::arg("pose"), py::arg("result"), py::arg("position_tolerance") = 1e-5,
          py::arg("rotation_tolerance") = 1e-4);

  py::class_<KdlReference>(m, "KdlReference",
                           "KDL's own solvers over an Arm's chain (baseline; not thread-safe)")
      .def(py::init<const Arm&, double>(), py::arg("arm"), py::arg("ik_eps") = 1e-5,
           py::keep_alive<1, 2>())
      .def(
          "fk",
          [](KdlReference& k, const Array& q) {
            return to_numpy(k.fk(Eigen::Map<const Eigen::VectorXd>(q.data(), q.size())));
          },
          py::arg("q"))
      .def(
          "jacobian",
          [](KdlReference& k, const Array& q) {
            return to_numpy(k.jacobian(Eigen::Map<const Eigen::VectorXd>(q.data(), q.size())));
          },
          py::arg("q"))
      .def(
          "ik_lma",
          [](KdlReference& k, const Array& pose, const Array& q0) {
            Eigen::VectorXd q;
            const int status = k.ik_lma(pose_matrix(pose, "IK target pose"),
                                        Eigen::Map<const Eigen::VectorXd>(q0.data(), q0.size()), q);
            return py::make_tuple(to_numpy(q), status);
          },
          py::arg("pose"), py::arg("q0"), "(q, KDL status): status >= 0 means success");
}
