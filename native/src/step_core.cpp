// The compiled physics step of fatigue_dhm_ros: the point-contact dynamics of
// fatigue_dhm_ros/core/simulation/physics.py (Physics._state_terms and Physics._substep_point) in C++,
// the same equations in the same order, so both back ends agree to rounding.
//
// Per substep: the free velocity v_f = v + h M⁻¹(τ − nle + Σ Jᵀw), the Delassus matrix
// G = Jc M⁻¹ Jcᵀ (+ ε on its diagonal) of the sole corners within reach of the floor, the
// contact impulses λ = argmin ½ λᵀGλ + (Jc v_f + gap)ᵀλ over the inscribed friction pyramid
// (DAQP 0.11.0, the solver and version of the Python path), v⁺ = v_f + M⁻¹Jcᵀλ and the
// semi-implicit Euler step q⁺ = q ⊕ h v⁺ on the Lie group.
//
// The Pinocchio algorithms are those of the pin wheel's libpinocchio_default (its explicit
// instantiations; native/CMakeLists.txt says what that asks of the build). The model comes in
// as the text archive of pinocchio.Model.saveToString(): no Python object of the wheel's
// bindings is touched.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/jacobian.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "model_io.hpp"

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

extern "C" {
#include "api.h"
}

namespace nb = nanobind;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Model = pinocchio::Model;
using Data = pinocchio::Data;

namespace {

constexpr double kInf = 1.0e30;   // DAQP_INF: the bound of a one-sided row (physics.py _INF)
constexpr int kFeet = 2;

struct ContactConfig {
  double h;                 // s, substep
  int substeps;
  double friction;          // Coulomb coefficient
  int faces;                // faces of the inscribed pyramid
  double erp;               // fraction of a penetration removed per substep
  double regularization;    // ε relative to the Delassus diagonal's mean
  double contact_distance;  // m
  double joint_damping;     // N·m·s/rad
};

// The pyramid rows of nc contacts, variables (λn (nc), λx λy interleaved): physics.py _cone_rows.
struct ConeRows {
  RowMatrixXd A;
  VectorXd bu, bl;
  std::vector<int> sense;
};

class PointContactStep {
 public:
  PointContactStep(const std::string& model_text, std::vector<int> sole_ids, const MatrixXd& corner_local,
                   std::vector<int> corner_foot, std::vector<int> external_ids, std::vector<int> coordinate_v,
                   double h, int substeps, double friction, int faces, double erp, double regularization,
                   double contact_distance, double joint_damping)
      : sole_ids_(std::move(sole_ids)), corner_local_(corner_local), corner_foot_(std::move(corner_foot)),
        external_ids_(std::move(external_ids)), coordinate_v_(std::move(coordinate_v)),
        cfg_{h, substeps, friction, faces, erp, regularization, contact_distance, joint_damping} {
    model_ = model_from_text(model_text);
    data_ = Data(model_);
    const Index nc8 = corner_local_.rows();
    if (sole_ids_.size() != kFeet || corner_local_.cols() != 3 || Index(corner_foot_.size()) != nc8)
      throw std::invalid_argument("PointContactStep: 2 soles, corner offsets (n, 3) and a foot per corner");
    if (substeps < 1 || faces < 3 || h <= 0.0) throw std::invalid_argument("PointContactStep: bad configuration");
    for (int id : sole_ids_) {
      check_frame(id);
      // the velocity entries a sole's Jacobian can have non-zero: the joints that support it
      for (pinocchio::JointIndex j : model_.supports[model_.frames[id].parentJoint])
        if (j > 0)   // joint 0 is the universe (no velocity entry, whatever its type says)
          for (int k = 0; k < model_.joints[j].nv(); ++k) support_cols_.push_back(model_.joints[j].idx_v() + k);
    }
    std::sort(support_cols_.begin(), support_cols_.end());
    support_cols_.erase(std::unique(support_cols_.begin(), support_cols_.end()), support_cols_.end());
    for (int id : external_ids_) check_frame(id);
    for (int i : coordinate_v_)
      if (i < 0 || i >= model_.nv) throw std::invalid_argument("PointContactStep: coordinate index out of range");
    const double pi = 3.14159265358979323846;
    const double mu_in = friction * std::cos(pi / faces);   // inscribed polygon of the cone section
    cone_.resize(faces, 3);
    for (int j = 0; j < faces; ++j) {
      const double ang = 2 * pi * j / faces;
      cone_.row(j) << -mu_in, std::cos(ang), std::sin(ang);
    }
    corner_pos_.resize(nc8, 3);
    corner_off_.resize(nc8, 3);
    corner_force_ = MatrixXd::Zero(nc8, 3);
    jfoot_ = MatrixXd::Zero(6 * kFeet, model_.nv);
    tau_ = VectorXd::Zero(model_.nv);
  }

  int nq() const { return model_.nq; }
  int nv() const { return model_.nv; }

  // One loop step (cfg_.substeps substeps) from (q, v) under the generalized torques tau_gen
  // (nv, base rows 0) and the external wrenches ext (nb, 6; world, at the frame origins).
  // Returns (q, v, mean foot wrenches (2, 6), corner forces of the last substep (8, 3),
  // status): status (−1, 0, 0) on success, else (substep, daqp exit flag, active corners)
  // of the contact problem that failed, with (q, v) those before that substep.
  std::tuple<VectorXd, VectorXd, MatrixXd, MatrixXd, std::tuple<int, int, int>> step(
      const VectorXd& q0, const VectorXd& v0, const VectorXd& tau_gen, const MatrixXd& ext) {
    if (q0.size() != model_.nq || v0.size() != model_.nv || tau_gen.size() != model_.nv)
      throw std::invalid_argument("PointContactStep.step: q, v, tau must have sizes nq, nv, nv");
    if (ext.rows() != Index(external_ids_.size()) || (ext.rows() > 0 && ext.cols() != 6))
      throw std::invalid_argument("PointContactStep.step: one wrench (6) per external frame");
    q_ = q0;
    v_ = v0;
    MatrixXd wrench_acc = MatrixXd::Zero(kFeet, 6);
    for (int s = 0; s < cfg_.substeps; ++s) {
      tau_ = tau_gen;
      if (cfg_.joint_damping > 0.0)
        for (int i : coordinate_v_) tau_[i] -= cfg_.joint_damping * v_[i];
      int flag = 0, nc = 0;
      if (!substep(ext, flag, nc))
        return {q_, v_, wrench_acc / cfg_.substeps, corner_force_, {s, flag, nc}};
      wrench_acc += wrench_sub_;
    }
    return {q_, v_, wrench_acc / cfg_.substeps, corner_force_, {-1, 0, 0}};
  }

 private:
  void check_frame(int id) const {
    if (id < 0 || id >= int(model_.nframes)) throw std::invalid_argument("PointContactStep: frame id out of range");
  }

  // physics.py _substep_point with the terms of _state_terms; false when DAQP fails.
  bool substep(const MatrixXd& ext, int& flag, int& nc_out) {
    const Model& m = model_;
    Data& d = data_;
    const double h = cfg_.h;
    minv_ = pinocchio::computeMinverse(m, d, q_);           // upper triangle valid
    minv_.triangularView<Eigen::StrictlyLower>() = minv_.transpose();
    pinocchio::computeJointJacobians(m, d);                 // at the placements computeMinverse left
    pinocchio::nonLinearEffects(m, d, q_, v_);
    rhs_ = tau_ - d.nle;
    add_external(ext, rhs_);
    // corners: placements, world offsets R r_i, heights (physics.py _update_corners)
    for (int foot = 0; foot < kFeet; ++foot) {
      const pinocchio::SE3& oMs = pinocchio::updateFramePlacement(m, d, sole_ids_[foot]);
      sole_rot_[foot] = oMs.rotation();
      sole_pos_[foot] = oMs.translation();
      frame_jacobian(sole_ids_[foot], jfoot_.middleRows(6 * foot, 6));
    }
    const Index nc8 = corner_local_.rows();
    active_.clear();
    for (Index i = 0; i < nc8; ++i) {
      const int foot = corner_foot_[i];
      corner_off_.row(i) = (sole_rot_[foot] * corner_local_.row(i).transpose()).transpose();
      corner_pos_.row(i) = corner_off_.row(i) + sole_pos_[foot].transpose();
      if (corner_pos_(i, 2) < cfg_.contact_distance) active_.push_back(int(i));
    }
    v_free_.noalias() = minv_ * rhs_;      // contact-free velocity v + h M⁻¹(τ − nle + Jᵀw)
    v_free_ *= h;
    v_free_ += v_;
    corner_force_.setZero();
    wrench_sub_ = MatrixXd::Zero(kFeet, 6);
    const Index nc = Index(active_.size());
    nc_out = int(nc);
    if (nc == 0) {                         // no corner within reach of the floor
      v_ = v_free_;
      integrate();
      return true;
    }
    // corner map C (3nc × 12): rows [normals z; tangents x, y interleaved], Cᵢ = [I, −[rᵢ]×]
    C_ = MatrixXd::Zero(3 * nc, 6 * kFeet);
    for (Index a = 0; a < nc; ++a) {
      const int i = active_[a];
      const Index col0 = 6 * corner_foot_[i];
      const Index rows[3] = {nc + 2 * a, nc + 2 * a + 1, a};   // x, y, z
      const double rx = corner_off_(i, 0), ry = corner_off_(i, 1), rz = corner_off_(i, 2);
      for (int k = 0; k < 3; ++k) C_(rows[k], col0 + k) = 1.0;
      // −[r]× = [[0, rz, −ry], [−rz, 0, rx], [ry, −rx, 0]]
      C_(rows[0], col0 + 4) = rz;
      C_(rows[0], col0 + 5) = -ry;
      C_(rows[1], col0 + 3) = -rz;
      C_(rows[1], col0 + 5) = rx;
      C_(rows[2], col0 + 3) = ry;
      C_(rows[2], col0 + 4) = -rx;
    }
    // Jc = C Jfoot (3nc × nv) is zero outside the columns of the legs' joints (support_cols_):
    // the products below skip those columns, the same sums without their zero terms.
    jfoot_s_ = jfoot_(Eigen::all, support_cols_);
    Jc_.noalias() = C_ * jfoot_s_;                        // (3nc × ns), the support columns of Jc
    minv_s_ = minv_(Eigen::all, support_cols_);
    MJ_.noalias() = minv_s_ * Jc_.transpose();            // M⁻¹Jcᵀ (nv × 3nc)
    MJ_s_ = MJ_(support_cols_, Eigen::all);
    G_.noalias() = Jc_ * MJ_s_;
    const double eps = cfg_.regularization * (G_.trace() / double(3 * nc) + 1e-12);
    G_.diagonal().array() += eps;
    v_free_s_ = v_free_(support_cols_);
    g_.noalias() = Jc_ * v_free_s_;
    for (Index a = 0; a < nc; ++a) {
      const double phi = corner_pos_(active_[a], 2);
      g_[a] += (phi > 0.0 ? phi : cfg_.erp * phi) / h;
    }
    const ConeRows& cone = cone_rows(int(nc));
    lam_.resize(3 * nc);
    dual_.resize(Index(cone.sense.size()));
    if (!solve_contact(cone, flag)) return false;
    impulse_.noalias() = C_.transpose() * lam_;           // foot wrenches × h, world, sole origins
    v_ = v_free_;
    v_.noalias() += MJ_ * lam_;
    integrate();
    for (int foot = 0; foot < kFeet; ++foot) wrench_sub_.row(foot) = impulse_.segment(6 * foot, 6).transpose() / h;
    for (Index a = 0; a < nc; ++a) {
      const int i = active_[a];
      corner_force_(i, 2) = lam_[a] / h;
      corner_force_(i, 0) = lam_[nc + 2 * a] / h;
      corner_force_(i, 1) = lam_[nc + 2 * a + 1] / h;
    }
    return true;
  }

  // DAQP on min ½ λᵀGλ + gᵀλ s.t. the pyramid, as daqp.solve(G, g, A, bu, bl, sense,
  // primal_tol=1e-9) of physics.py: the same defaults, the same row-major data.
  bool solve_contact(const ConeRows& cone, int& flag) {
    Gr_ = G_;                                // DAQP reads H row-major (symmetric: the same)
    sense_ = cone.sense;
    DAQPProblem qp;
    qp.n = int(lam_.size());
    qp.m = int(cone.bu.size());
    qp.ms = qp.m - int(cone.A.rows());
    qp.H = Gr_.data();
    qp.f = g_.data();
    qp.A = const_cast<double*>(cone.A.data());
    qp.bupper = const_cast<double*>(cone.bu.data());
    qp.blower = const_cast<double*>(cone.bl.data());
    qp.sense = sense_.data();
    qp.break_points = nullptr;
    qp.nh = 0;
    qp.problem_type = 0;
    DAQPSettings settings;
    daqp_default_settings(&settings);
    settings.primal_tol = 1e-9;
    DAQPResult res{};
    res.x = lam_.data();
    res.lam = dual_.data();
    daqp_quadprog(&res, &qp, &settings);
    flag = res.exitflag;
    return flag >= 1 && std::isfinite(lam_.sum());
  }

  const ConeRows& cone_rows(int nc) {
    auto it = cone_cache_.find(nc);
    if (it != cone_cache_.end()) return it->second;
    const int k = int(cone_.rows());
    ConeRows r;
    r.A = RowMatrixXd::Zero(k * nc, 3 * nc);
    for (int i = 0; i < nc; ++i) {
      r.A.block(k * i, i, k, 1) = cone_.col(0);
      r.A.block(k * i, nc + 2 * i, k, 1) = cone_.col(1);
      r.A.block(k * i, nc + 2 * i + 1, k, 1) = cone_.col(2);
    }
    r.bu.resize(nc + k * nc);
    r.bl.resize(nc + k * nc);
    r.bu << VectorXd::Constant(nc, kInf), VectorXd::Zero(k * nc);
    r.bl << VectorXd::Zero(nc), VectorXd::Constant(k * nc, -kInf);
    r.sense.assign(nc + k * nc, 0);
    return cone_cache_.emplace(nc, std::move(r)).first->second;
  }

  // J (6 × nv) of frame id, LOCAL_WORLD_ALIGNED, from the joint Jacobians of the current q
  template <typename Block>
  void frame_jacobian(int id, Block J) {
    jtmp_.setZero(6, model_.nv);
    pinocchio::getFrameJacobian(model_, data_, pinocchio::FrameIndex(id), pinocchio::LOCAL_WORLD_ALIGNED, jtmp_);
    J = jtmp_;
  }

  // rhs += Σ Jᵀw over the external frames whose wrench is not zero (physics.py _external_generalized)
  void add_external(const MatrixXd& ext, VectorXd& rhs) {
    bool any = false;
    for (Index b = 0; b < ext.rows(); ++b) any = any || (ext.row(b).array() != 0.0).any();
    if (!any) return;
    ext_gen_ = VectorXd::Zero(model_.nv);
    for (Index b = 0; b < ext.rows(); ++b) {
      if (!(ext.row(b).array() != 0.0).any()) continue;
      pinocchio::updateFramePlacement(model_, data_, pinocchio::FrameIndex(external_ids_[b]));
      jtmp_.setZero(6, model_.nv);
      pinocchio::getFrameJacobian(model_, data_, pinocchio::FrameIndex(external_ids_[b]),
                                  pinocchio::LOCAL_WORLD_ALIGNED, jtmp_);
      ext_gen_.noalias() += jtmp_.transpose() * ext.row(b).transpose();
    }
    rhs += ext_gen_;
  }

  void integrate() {
    dq_ = v_ * cfg_.h;
    q_next_.resize(model_.nq);
    pinocchio::integrate(model_, q_, dq_, q_next_);
    q_ = q_next_;
  }

  Model model_;
  Data data_;
  std::vector<int> sole_ids_;
  MatrixXd corner_local_;
  std::vector<int> corner_foot_;
  std::vector<int> external_ids_;
  std::vector<int> coordinate_v_;
  ContactConfig cfg_;
  MatrixXd cone_;
  std::map<int, ConeRows> cone_cache_;
  // state and work buffers of one substep
  VectorXd q_, v_, tau_, rhs_, v_free_, ext_gen_, g_, lam_, dual_, impulse_, dq_, q_next_;
  MatrixXd minv_, jfoot_, jtmp_, C_, Jc_, MJ_, G_, corner_pos_, corner_off_, corner_force_, wrench_sub_;
  std::vector<Index> support_cols_;             // velocity entries of the joints under the soles
  MatrixXd jfoot_s_, minv_s_, MJ_s_;            // their columns (rows) of Jfoot, M⁻¹, M⁻¹Jcᵀ
  VectorXd v_free_s_;
  RowMatrixXd Gr_;
  std::vector<int> sense_, active_;
  Eigen::Matrix3d sole_rot_[kFeet];
  Eigen::Vector3d sole_pos_[kFeet];
};

}  // namespace

NB_MODULE(fatigue_dhm_step_core, mod) {
  mod.doc() = "Compiled physics step of fatigue_dhm_ros (core/simulation/physics.py point contacts)";
  mod.attr("DAQP_VERSION") = "0.11.0";
  mod.attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;
  nb::class_<PointContactStep>(mod, "PointContactStep")
      .def(nb::init<const std::string&, std::vector<int>, const MatrixXd&, std::vector<int>, std::vector<int>,
                    std::vector<int>, double, int, double, int, double, double, double, double>(),
           nb::arg("model_text"), nb::arg("sole_ids"), nb::arg("corner_local"), nb::arg("corner_foot"),
           nb::arg("external_ids"), nb::arg("coordinate_v"), nb::arg("h"), nb::arg("substeps"),
           nb::arg("friction"), nb::arg("faces"), nb::arg("erp"), nb::arg("regularization"),
           nb::arg("contact_distance"), nb::arg("joint_damping"))
      .def_prop_ro("nq", &PointContactStep::nq)
      .def_prop_ro("nv", &PointContactStep::nv)
      .def("step", &PointContactStep::step, nb::arg("q"), nb::arg("v"), nb::arg("tau"), nb::arg("external"),
           "One loop step: (q, v, mean foot wrenches (2, 6), corner forces (8, 3), status) where status is\n"
           "(-1, 0, 0) on success, else (substep, daqp exit flag, active corners) of the failed contact problem.");
}
