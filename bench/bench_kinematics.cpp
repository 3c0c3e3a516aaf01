// Benchmark: all frame poses + the Jacobians the IK needs (both hands, both
// soles, head, chest, root) + the CoM Jacobian, for iCubNancy01, against KDL
// doing the same work (FK of the 7 frames, their 7 Jacobians, the CoM from all
// segment frames) on the same configurations in the same run.
#include <benchmark/benchmark.h>
#include <kdl/jntarray.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <cstdlib>
#include <random>

#include "prescient/kinematics/icub_nancy01.hpp"

namespace {

using prescient::kinematics::NancyKinematics;
namespace gen = prescient::generated::icub_nancy01;

std::vector<NancyKinematics::JointVector> configurations() {
  std::mt19937_64 rng(99);
  std::vector<NancyKinematics::JointVector> qs(256);
  for (auto& q : qs)
    for (int j = 0; j < gen::kDofs; ++j) q[j] = std::uniform_real_distribution<double>(gen::kJointTable[j].lower, gen::kJointTable[j].upper)(rng);
  return qs;
}

void BM_PrescientFkJacobiansCom(benchmark::State& state) {
  const auto qs = configurations();
  NancyKinematics kin;
  NancyKinematics::FrameJacobian J[gen::kFrames];
  NancyKinematics::PointJacobian Jc;
  prescient::kinematics::Pose base;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(kin.update(base, qs[i++ % qs.size()]));
    for (int f = 0; f < gen::kFrames; ++f) benchmark::DoNotOptimize(kin.frameJacobian(f, J[f]));
    benchmark::DoNotOptimize(kin.comJacobian(Jc));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PrescientFkJacobiansCom);

void BM_KdlFkJacobiansCom(benchmark::State& state) {
  const char* shared = std::getenv("PRESCIENT_SHARED_DIR");
  const std::string urdf = std::string(shared ? shared : PRESCIENT_DEFAULT_SHARED) + "/robots/icub-models/iCub/robots/iCubNancy01/model.urdf";
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(urdf, tree)) {
    state.SkipWithError("skipped: model not found (set PRESCIENT_SHARED_DIR)");
    return;
  }
  std::map<std::string, unsigned> qnr;
  for (const auto& [name, el] : tree.getSegments())
    if (GetTreeElementSegment(el).getJoint().getType() != KDL::Joint::None) qnr[GetTreeElementSegment(el).getJoint().getName()] = GetTreeElementQNr(el);
  KDL::TreeFkSolverPos_recursive fk(tree);
  KDL::TreeJntToJacSolver jac(tree);
  std::vector<KDL::JntArray> qs;
  for (const auto& q : configurations()) {
    KDL::JntArray a(tree.getNrOfJoints());
    for (int j = 0; j < gen::kDofs; ++j) a(qnr.at(gen::kJointTable[j].name)) = q[j];
    qs.push_back(a);
  }
  std::vector<std::pair<std::string, KDL::Segment>> massive;
  for (const auto& [name, el] : tree.getSegments())
    if (GetTreeElementSegment(el).getInertia().getMass() > 0) massive.push_back({name, GetTreeElementSegment(el)});
  KDL::Jacobian J(tree.getNrOfJoints());
  KDL::Frame f;
  std::size_t i = 0;
  for (auto _ : state) {
    const KDL::JntArray& q = qs[i++ % qs.size()];
    for (int fr = 0; fr < gen::kFrames; ++fr) {
      fk.JntToCart(q, f, gen::kFrameTable[fr].name);
      jac.JntToJac(q, J, gen::kFrameTable[fr].name);
    }
    KDL::Vector c = KDL::Vector::Zero();
    for (const auto& [name, seg] : massive) {
      fk.JntToCart(q, f, name);
      c += seg.getInertia().getMass() * (f * seg.getInertia().getCOG());
    }
    benchmark::DoNotOptimize(c);
    benchmark::DoNotOptimize(J.data(0, 0));
  }
}
BENCHMARK(BM_KdlFkJacobiansCom);

}  // namespace

BENCHMARK_MAIN();
