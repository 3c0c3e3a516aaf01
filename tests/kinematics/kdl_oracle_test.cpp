// FK, frame Jacobians and CoM of the generated robot against KDL (kdl_parser on
// the same URDF), an independent implementation, on 10,000 seeded random
// configurations within the joint limits and random floating-base poses.
#include <gtest/gtest.h>
#include <kdl/jntarray.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <Eigen/Geometry>
#include <map>
#include <random>
#include <string>

#include PRESCIENT_TEST_ROBOT_HEADER
#include "prescient/kinematics/kinematics.hpp"
#include "support/shared_data.hpp"

namespace {

using Robot = PRESCIENT_TEST_ROBOT_NS::Robot;
using Kin = prescient::kinematics::Kinematics<Robot>;
using prescient::kinematics::Pose;

struct Oracle {
  KDL::Tree tree;
  std::map<std::string, unsigned> qnr_of_joint;
  std::vector<int> kdl_index_of_dof;  // our dof -> KDL q index
  std::unique_ptr<KDL::TreeFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::TreeJntToJacSolver> jac;

  explicit Oracle(const std::string& urdf) {
    if (!kdl_parser::treeFromFile(urdf, tree)) throw std::runtime_error("kdl_parser failed on " + urdf);
    for (const auto& [name, el] : tree.getSegments()) {
      const KDL::Segment& s = GetTreeElementSegment(el);
      if (s.getJoint().getType() != KDL::Joint::None) qnr_of_joint[s.getJoint().getName()] = GetTreeElementQNr(el);
    }
    for (int j = 0; j < Robot::kDofs; ++j) kdl_index_of_dof.push_back(static_cast<int>(qnr_of_joint.at(Robot::joints()[j].name)));
    fk = std::make_unique<KDL::TreeFkSolverPos_recursive>(tree);
    jac = std::make_unique<KDL::TreeJntToJacSolver>(tree);
  }

  KDL::JntArray toKdl(const Kin::JointVector& q) const {
    KDL::JntArray a(tree.getNrOfJoints());
    for (int j = 0; j < Robot::kDofs; ++j) a(static_cast<unsigned>(kdl_index_of_dof[static_cast<std::size_t>(j)])) = q[j];
    return a;
  }
};

Pose toPose(const KDL::Frame& f) {
  Pose p;
  for (int i = 0; i < 3; ++i) {
    p.p[i] = f.p(i);
    for (int j = 0; j < 3; ++j) p.R(i, j) = f.M(i, j);
  }
  return p;
}

Pose compose(const Pose& a, const Pose& b) {
  Pose c;
  c.R = a.R * b.R;
  c.p = a.p + a.R * b.p;
  return c;
}

struct Sampler {
  std::mt19937_64 rng{12345};
  Kin::JointVector q() {
    Kin::JointVector v;
    for (int j = 0; j < Robot::kDofs; ++j) {
      std::uniform_real_distribution<double> u(Robot::joints()[j].lower, Robot::joints()[j].upper);
      v[j] = u(rng);
    }
    return v;
  }
  Pose base() {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Quaterniond r(n(rng), n(rng), n(rng), n(rng));
    Pose p;
    p.R = r.normalized().toRotationMatrix();
    p.p = Eigen::Vector3d(n(rng), n(rng), n(rng));
    return p;
  }
};

Eigen::Vector3d kdlCom(const Oracle& o, const KDL::JntArray& qk, const Pose& base, double* mass_out) {
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double mass = 0;
  for (const auto& [name, el] : o.tree.getSegments()) {
    const KDL::Segment& s = GetTreeElementSegment(el);
    const double m = s.getInertia().getMass();
    if (m <= 0) continue;
    KDL::Frame f;
    if (o.fk->JntToCart(qk, f, name) < 0) throw std::runtime_error("KDL FK failed for " + name);
    const KDL::Vector c = f * s.getInertia().getCOG();
    moment += m * (base.p + base.R * Eigen::Vector3d(c.x(), c.y(), c.z()));
    mass += m;
  }
  if (mass_out) *mass_out = mass;
  return moment / mass;
}

class KdlOracle : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string rel = PRESCIENT_TEST_URDF;
    urdf_ = prescient::test::sharedPath(rel);
    if (urdf_.empty()) GTEST_SKIP() << "skipped: model not found: " << rel << " (set PRESCIENT_SHARED_DIR)";
    oracle_ = std::make_unique<Oracle>(urdf_);
  }
  std::string urdf_;
  std::unique_ptr<Oracle> oracle_;
};

TEST_F(KdlOracle, PosesJacobiansAndComMatchKdlOn10000RandomConfigurations) {
  Sampler sampler;
  Kin kin;
  double max_pos = 0, max_rot = 0, max_jac = 0, max_com = 0;
  Kin::FrameJacobian J;
  KDL::Jacobian kj(oracle_->tree.getNrOfJoints());
  for (int trial = 0; trial < 10000; ++trial) {
    const Pose base = sampler.base();
    const Kin::JointVector q = sampler.q();
    ASSERT_EQ(kin.update(base, q), prescient::kinematics::Status::kOk);
    const KDL::JntArray qk = oracle_->toKdl(q);
    // Every body frame and named frame.
    for (int b = 0; b < Robot::kBodies; ++b) {
      KDL::Frame f;
      ASSERT_GE(oracle_->fk->JntToCart(qk, f, Robot::bodies()[b].name), 0);
      const Pose ref = compose(base, toPose(f));
      max_pos = std::max(max_pos, (kin.bodyPose(b).p - ref.p).cwiseAbs().maxCoeff());
      max_rot = std::max(max_rot, (kin.bodyPose(b).R - ref.R).cwiseAbs().maxCoeff());
    }
    for (int fi = 0; fi < Robot::kFrames; ++fi) {
      KDL::Frame f;
      const char* link = Robot::frames()[fi].name;
      ASSERT_GE(oracle_->fk->JntToCart(qk, f, link), 0);
      const Pose ref = compose(base, toPose(f));
      max_pos = std::max(max_pos, (kin.framePose(fi).p - ref.p).cwiseAbs().maxCoeff());
      max_rot = std::max(max_rot, (kin.framePose(fi).R - ref.R).cwiseAbs().maxCoeff());
      // Jacobian: KDL gives joint columns in the root frame, reference point at
      // the frame's origin; rotate them into the world. The base columns follow
      // from rigid-body motion: v = v_b + w_b x (x - p_b), w = w_b.
      if (trial % 5 == 0) {
        ASSERT_GE(oracle_->jac->JntToJac(qk, kj, link), 0);
        ASSERT_EQ(kin.frameJacobian(fi, J), prescient::kinematics::Status::kOk);
        Eigen::Matrix<double, 6, Kin::kVelocities> ref_j = Eigen::Matrix<double, 6, Kin::kVelocities>::Zero();
        ref_j.block<3, 3>(0, 0).setIdentity();
        const Eigen::Vector3d r = ref.p - base.p;
        Eigen::Matrix3d rx;
        rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
        ref_j.block<3, 3>(0, 3) = -rx;
        ref_j.block<3, 3>(3, 3).setIdentity();
        for (int j = 0; j < Robot::kDofs; ++j) {
          const unsigned c = static_cast<unsigned>(oracle_->kdl_index_of_dof[static_cast<std::size_t>(j)]);
          Eigen::Vector3d v(kj(0, c), kj(1, c), kj(2, c)), w(kj(3, c), kj(4, c), kj(5, c));
          ref_j.block<3, 1>(0, 6 + j) = base.R * v;
          ref_j.block<3, 1>(3, 6 + j) = base.R * w;
        }
        max_jac = std::max(max_jac, (J - ref_j).cwiseAbs().maxCoeff());
      }
    }
    if (trial % 10 == 0) {
      double mass = 0;
      const Eigen::Vector3d c = kdlCom(*oracle_, qk, base, &mass);
      max_com = std::max(max_com, (kin.com() - c).cwiseAbs().maxCoeff());
      EXPECT_NEAR(kin.totalMass(), mass, 1e-9);
    }
  }
  std::printf("[kdl] %s: max |pos| err %.3g m, max |R| err %.3g, max |J| err %.3g, max |CoM| err %.3g m\n", PRESCIENT_TEST_URDF, max_pos,
              max_rot, max_jac, max_com);
  EXPECT_LE(max_pos, 1e-9);
  EXPECT_LE(max_rot, 1e-9);
  EXPECT_LE(max_jac, 1e-9);
  EXPECT_LE(max_com, 1e-9);
}

TEST_F(KdlOracle, ComJacobianMatchesFiniteDifferencesOfKdlCom) {
  Sampler sampler;
  Kin kin;
  Kin::PointJacobian Jc;
  double max_err = 0;
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const Pose base = sampler.base();
    const Kin::JointVector q = sampler.q();
    ASSERT_EQ(kin.update(base, q), prescient::kinematics::Status::kOk);
    ASSERT_EQ(kin.comJacobian(Jc), prescient::kinematics::Status::kOk);
    for (int j = 0; j < Robot::kDofs; ++j) {
      Kin::JointVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Vector3d d =
          (kdlCom(*oracle_, oracle_->toKdl(qp), base, nullptr) - kdlCom(*oracle_, oracle_->toKdl(qm), base, nullptr)) / (2 * h);
      max_err = std::max(max_err, (Jc.col(6 + j) - d).cwiseAbs().maxCoeff());
    }
    // Base twist columns: translate and rotate the base, differentiate the KDL CoM.
    for (int k = 0; k < 6; ++k) {
      Pose bp = base, bm = base;
      if (k < 3) {
        bp.p[k] += h;
        bm.p[k] -= h;
      } else {
        const Eigen::Vector3d w = Eigen::Vector3d::Unit(k - 3);
        // World-frame rotation of the base about its origin.
        bp.R = Eigen::AngleAxisd(h, w).toRotationMatrix() * base.R;
        bm.R = Eigen::AngleAxisd(-h, w).toRotationMatrix() * base.R;
      }
      const KDL::JntArray qk = oracle_->toKdl(q);
      const Eigen::Vector3d d = (kdlCom(*oracle_, qk, bp, nullptr) - kdlCom(*oracle_, qk, bm, nullptr)) / (2 * h);
      max_err = std::max(max_err, (Jc.col(k) - d).cwiseAbs().maxCoeff());
    }
  }
  std::printf("[kdl] %s: CoM Jacobian vs central differences of the KDL CoM: max err %.3g\n", PRESCIENT_TEST_URDF, max_err);
  EXPECT_LE(max_err, 1e-7);
}

}  // namespace
