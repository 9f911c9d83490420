// Speed of the per-cycle robot-model calls (not a test). Run:
//   build/bin/bench_robot_model
#include <benchmark/benchmark.h>

#include <random>

#include "pivot/robot_model/ik.h"

namespace pivot::robot_model {
namespace {

const Model& TheModel() {
  static const Model model = LoadModel(DefaultUrdfPath());
  return model;
}

ConfigVector Stand() { return StandingConfiguration(TheModel(), Model::HalfSitting()); }

void BM_ForwardKinematics(benchmark::State& state) {
  const Model& m = TheModel();
  Data d(m);
  const ConfigVector q = Stand();
  for (auto _ : state) {
    ForwardKinematics(m, q, &d);
    benchmark::DoNotOptimize(d.com);
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_FrameJacobianHand(benchmark::State& state) {
  const Model& m = TheModel();
  Data d(m);
  ForwardKinematics(m, Stand(), &d);
  const int f = m.FrameIndex("r_hand_contact");
  Matrix6x36 J;
  for (auto _ : state) {
    FrameJacobian(m, d, f, &J);
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_FrameJacobianHand);

// FK plus the Jacobians a control cycle uses: both hands, both soles, CoM, CMM.
void BM_CycleFkAllJacobiansCmm(benchmark::State& state) {
  const Model& m = TheModel();
  Data d(m);
  const ConfigVector q = Stand();
  const int frames[4] = {m.FrameIndex("r_hand_contact"), m.FrameIndex("l_hand_contact"),
                         m.FrameIndex("r_sole"), m.FrameIndex("l_sole")};
  Matrix6x36 J[4], A;
  Matrix3x36 Jc;
  for (auto _ : state) {
    ForwardKinematics(m, q, &d);
    for (int i = 0; i < 4; ++i) FrameJacobian(m, d, frames[i], &J[i]);
    ComJacobian(m, d, &Jc);
    CentroidalMomentumMatrix(m, d, &A);
    benchmark::DoNotOptimize(A);
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_CycleFkAllJacobiansCmm);

void BM_AllFrameJacobians(benchmark::State& state) {
  const Model& m = TheModel();
  Data d(m);
  ForwardKinematics(m, Stand(), &d);
  Matrix6x36 J;
  for (auto _ : state) {
    for (int f = 0; f < m.num_frames(); ++f) {
      FrameJacobian(m, d, f, &J);
      benchmark::DoNotOptimize(J);
    }
  }
  state.counters["frames"] = m.num_frames();
}
BENCHMARK(BM_AllFrameJacobians);

void BM_ComJacobian(benchmark::State& state) {
  const Model& m = TheModel();
  Data d(m);
  ForwardKinematics(m, Stand(), &d);
  Matrix3x36 J;
  for (auto _ : state) {
    ComJacobian(m, d, &J);
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_ComJacobian);

void BM_CentroidalMomentumMatrix(benchmark::State& state) {
  const Model& m = TheModel();
  Data d(m);
  ForwardKinematics(m, Stand(), &d);
  Matrix6x36 A;
  for (auto _ : state) {
    CentroidalMomentumMatrix(m, d, &A);
    benchmark::DoNotOptimize(A);
  }
}
BENCHMARK(BM_CentroidalMomentumMatrix);

std::vector<IkTarget> Targets(const Model& m) {
  return {IkTarget::PositionAxis(m.FrameIndex("r_hand_contact"), Eigen::Vector3d(0.38, -0.175, 0.62),
                                 Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()),
          IkTarget::PositionAxis(m.FrameIndex("l_hand_contact"), Eigen::Vector3d(0.38, 0.175, 0.62),
                                 Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY())};
}

// One DLS iteration with 2 hand targets + 2 sole pose targets, floating base, all joints free.
void BM_IkIteration(benchmark::State& state) {
  const Model& m = TheModel();
  IkWorkspace ws(m);
  const ConfigVector q0 = Stand();
  Data d(m);
  ForwardKinematics(m, q0, &d);
  std::vector<IkTarget> t = Targets(m);
  for (const char* s : {"r_sole", "l_sole"}) {
    t.push_back(IkTarget::Pose(m.FrameIndex(s), d.frame_pose[m.FrameIndex(s)]));
  }
  IkOptions o;
  ConfigVector q = q0;
  for (auto _ : state) {
    q = q0;
    benchmark::DoNotOptimize(IkIteration(m, t, o, &q, &ws));
  }
}
BENCHMARK(BM_IkIteration);

// Full solve of the grasp posture from half-sitting (arms only).
void BM_SolveIkGrasp(benchmark::State& state) {
  const Model& m = TheModel();
  IkWorkspace ws(m);
  const ConfigVector q0 = Stand();
  const std::vector<IkTarget> t = Targets(m);
  IkOptions o;
  o.fixed_base = true;
  for (int j = 0; j < 16; ++j) o.locked.set(j);
  int iterations = 0;
  for (auto _ : state) {
    ConfigVector q = q0;
    iterations = SolveIk(m, t, o, &q, &ws).iterations;
    benchmark::DoNotOptimize(q);
  }
  state.counters["ik_iterations"] = iterations;
}
BENCHMARK(BM_SolveIkGrasp);

}  // namespace
}  // namespace pivot::robot_model

BENCHMARK_MAIN();
