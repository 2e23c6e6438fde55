// Whole-body imitation speed: a cold solve of the bundled can-disposal targets (scene s4, one
// arm, K = 102 with the bundled skill, every term on: goals, smoothness, base motion, posture,
// clearance to the scene and to the robot itself, view, base-speed penalty; one approach candidate,
// and the default three); warm replans with a committed prefix after an online correction (the
// executive's 100 Hz path); both arms on one time base (K = 200, a seeded reachable set); retiming
// 200 waypoints × 17 DOF.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>

#include "core/assets.h"
#include "grounding/compile.h"
#include "wholebody/reachable.h"
#include "wholebody/retime.h"
#include "wholebody/solver.h"
#include "wholebody/wholebody.h"

namespace {

using namespace saki;

struct CanDisposal {
  robot::Model model = robot::Model::LoadMjcf(core::AssetPath("robots/ranger_nero.xml"));
  scene::Scene scene = scene::LoadScene(core::AssetPath("scenes/s4.scene.json"));
  grounding::InvocationTargets targets;
  CanDisposal() {
    const assembly::Sequence seq =
        assembly::Assemble(scene, assembly::LoadGoal(core::AssetPath("goals/s4.goal.json")),
                           assembly::LoadSkillDirectory(core::AssetPath("skills")));
    targets =
        grounding::CompileSequence(seq, scene, skill::LoadObjectModels(core::AssetPath("objects")))
            .invocations.front();
  }
};

void Report(benchmark::State& state, const wholebody::InvocationPlan& p) {
  state.counters["K"] = p.problem.problem.K();
  state.counters["iterations"] = p.summary.iterations;
  state.counters["evals"] = p.summary.cost_evaluations;
  state.counters["jacobians"] = p.summary.jacobian_evaluations;
  state.counters["factorizations"] = p.summary.factorizations;
  state.counters["cost"] = p.summary.total_cost;
  state.counters["ok"] = p.summary.status == wholebody::Status::kOk;
  state.counters["build_ms"] = 1e3 * p.summary.build_seconds;
  state.counters["seed_ms"] = 1e3 * p.summary.seed_seconds;
  state.counters["solve_ms"] = 1e3 * p.summary.solve_seconds;
  state.counters["measure_ms"] = 1e3 * p.summary.measure_seconds;
  state.counters["retime_ms"] = 1e3 * p.summary.retime_seconds;
}

void BM_WholebodyCold(benchmark::State& state) {
  const CanDisposal c;
  wholebody::SolveOptions options;
  options.yaw_offsets = {0.0};
  options.solver.log = std::getenv("SAKI_SOLVER_LOG") != nullptr;
  wholebody::InvocationPlan p;
  for (auto _ : state) {
    p = wholebody::Solve(c.model, c.targets, c.scene, c.model.HomeConfiguration(), options);
    benchmark::DoNotOptimize(p.z.data());
  }
  Report(state, p);
}
BENCHMARK(BM_WholebodyCold)->Unit(benchmark::kMillisecond);

void BM_WholebodyColdThreeCandidates(benchmark::State& state) {
  const CanDisposal c;
  wholebody::InvocationPlan p;
  for (auto _ : state) {
    p = wholebody::Solve(c.model, c.targets, c.scene, c.model.HomeConfiguration());
    benchmark::DoNotOptimize(p.z.data());
  }
  Report(state, p);
}
BENCHMARK(BM_WholebodyColdThreeCandidates)->Unit(benchmark::kMillisecond);

// Each replan: the destination estimate moves by a few centimetres and everything up to a
// boundary inside the transfer stays; the per-call times give the 99th percentile.
void BM_WholebodyWarm(benchmark::State& state) {
  const CanDisposal c;
  const wholebody::InvocationPlan source =
      wholebody::Solve(c.model, c.targets, c.scene, c.model.HomeConfiguration());
  std::mt19937 rng(7);
  std::uniform_real_distribution<> shift(-0.04, 0.04);
  const int M = static_cast<int>(c.targets.samples.size());
  std::vector<double> ms;
  int ok = 0, calls = 0;
  double build = 0, solve = 0, measure = 0, retime = 0, iterations = 0, factorizations = 0,
         worst_pos = 0, worst_ang = 0;
  for (auto _ : state) {
    const int j = M / 5 + static_cast<int>(rng() % (M / 3));
    const grounding::RetargetResult r =
        grounding::Retarget(c.targets, c.targets.samples[j].s, {shift(rng), shift(rng)});
    const auto t0 = std::chrono::steady_clock::now();
    wholebody::SolveOptions o;
    if (const char* cap = std::getenv("SAKI_REPLAN_ITERATIONS"))
      o.replan_iterations = std::atoi(cap);
    const wholebody::InvocationPlan p = wholebody::Replan(c.model, source, r.targets, c.scene,
                                                          source.problem.first_transport + j, o);
    worst_pos = std::max(worst_pos, p.summary.max_position_error);
    worst_ang = std::max(worst_ang, p.summary.max_angle_error);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ok += p.summary.status == wholebody::Status::kOk;
    ++calls;
    build += p.summary.build_seconds;
    solve += p.summary.solve_seconds;
    measure += p.summary.measure_seconds;
    retime += p.summary.retime_seconds;
    iterations += p.summary.iterations;
    factorizations += p.summary.factorizations;
    benchmark::DoNotOptimize(p.z.data());
  }
  std::sort(ms.begin(), ms.end());
  state.counters["p99_ms"] =
      ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * ms.size()))];
  state.counters["ok_fraction"] = static_cast<double>(ok) / calls;
  state.counters["iterations"] = iterations / calls;
  state.counters["factorizations"] = factorizations / calls;
  state.counters["worst_pos"] = worst_pos;
  state.counters["worst_ang"] = worst_ang;
  state.counters["build_ms"] = 1e3 * build / calls;
  state.counters["solve_ms"] = 1e3 * solve / calls;
  state.counters["measure_ms"] = 1e3 * measure / calls;
  state.counters["retime_ms"] = 1e3 * retime / calls;
}
BENCHMARK(BM_WholebodyWarm)->Unit(benchmark::kMillisecond)->Iterations(100);

void BM_WholebodyBimanual(benchmark::State& state) {
  const robot::Model model = robot::Model::LoadMjcf(core::AssetPath("robots/ranger_nero.xml"));
  const wholebody::Reachable r = wholebody::MakeReachable(model, 11, 200, true);
  wholebody::SolverReport report;
  for (auto _ : state) {
    wholebody::Problem P = r.problem;
    wholebody::SeedSequentially(&P, {});
    wholebody::BandedSolver solver(P);
    Eigen::VectorXd x = solver.evaluator().Pack(P.z_init);
    report = solver.Solve(&x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["iterations"] = report.iterations;
}
BENCHMARK(BM_WholebodyBimanual)->Unit(benchmark::kMillisecond);

// The banded Cholesky kernels on their own: K samples of n variables (one arm with the base,
// K = 102, n = 10: the cold solve's size; both arms, K = 200, n = 17), a seeded diagonally
// dominant banded system. Factor: one full factorization; solve: one forward and backward pass.
std::vector<Eigen::MatrixXd> SeededBandedSystem(int K, int n) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<> u(-1.0, 1.0);
  std::vector<Eigen::MatrixXd> blocks(3 * K, Eigen::MatrixXd::Zero(n, n));
  for (int k = 0; k < K; ++k) {
    for (int d = 0; d <= 2 && k + d < K; ++d) {
      Eigen::MatrixXd& B = blocks[wholebody::Evaluator::BlockIndex(k + d, k)];
      for (int j = 0; j < n; ++j) {
        for (int i = d == 0 ? j : 0; i < n; ++i) B(i, j) = u(rng);
      }
    }
    // Each row holds at most 5 n entries of magnitude ≤ 1: dominance makes it positive definite.
    blocks[wholebody::Evaluator::BlockIndex(k, k)].diagonal().array() += 5.0 * n + 1.0;
  }
  return blocks;
}

void BM_BandedFactor(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0)), n = static_cast<int>(state.range(1));
  const std::vector<Eigen::MatrixXd> H = SeededBandedSystem(K, n);
  wholebody::BandedCholesky cholesky(K, n);
  std::vector<Eigen::MatrixXd> L = H;
  for (auto _ : state) {
    state.PauseTiming();
    for (std::size_t b = 0; b < H.size(); ++b) L[b] = H[b];
    state.ResumeTiming();
    if (!cholesky.Factor(&L)) state.SkipWithError("not positive definite");
    benchmark::DoNotOptimize(L.front().data());
  }
}
BENCHMARK(BM_BandedFactor)->Args({102, 10})->Args({200, 17})->Unit(benchmark::kMicrosecond);

void BM_BandedSolve(benchmark::State& state) {
  const int K = static_cast<int>(state.range(0)), n = static_cast<int>(state.range(1));
  std::vector<Eigen::MatrixXd> L = SeededBandedSystem(K, n);
  wholebody::BandedCholesky cholesky(K, n);
  if (!cholesky.Factor(&L)) state.SkipWithError("not positive definite");
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(K * n, -1.0, 1.0);
  Eigen::VectorXd x = b;
  for (auto _ : state) {
    x = b;
    cholesky.Solve(L, &x);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_BandedSolve)->Args({102, 10})->Args({200, 17})->Unit(benchmark::kMicrosecond);

void BM_Retime200x17(benchmark::State& state) {
  std::mt19937 rng(3);
  std::normal_distribution<> step(0, 0.02);
  std::vector<Eigen::VectorXd> q(200, Eigen::VectorXd::Zero(17));
  Eigen::VectorXd v = Eigen::VectorXd::Zero(17);
  for (int i = 1; i < 200; ++i) {
    for (int j = 0; j < 17; ++j) v[j] = 0.9 * v[j] + step(rng);
    q[i] = q[i - 1] + v;
  }
  const Eigen::VectorXd vmax = Eigen::VectorXd::Constant(17, 1.0);
  const Eigen::VectorXd amax = Eigen::VectorXd::Constant(17, 2.0);
  int passes = 0;
  for (auto _ : state) {
    const wholebody::RetimeResult r = wholebody::Retime(q, vmax, amax, Eigen::VectorXd::Zero(17));
    passes = r.repair_passes;
    benchmark::DoNotOptimize(r.t.data());
  }
  state.counters["repair_passes"] = passes;
}
BENCHMARK(BM_Retime200x17)->Unit(benchmark::kMillisecond);

}  // namespace
