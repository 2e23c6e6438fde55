// The benchmark peer: the cold can-disposal problem (the same targets, terms, analytic Jacobians,
// seeded start and tolerances as BM_WholebodyCold's one candidate) solved by Ceres
// (Levenberg–Marquardt, SPARSE_NORMAL_CHOLESKY, one thread) and by SAKI's banded solver. Ceres
// sees the problem as one residual block per sample window (the rows whose last sample is k, on
// samples k − 2 … k: Evaluator::EvaluateWindow), fixed samples constant, joint bounds as bounds.
// Each runs to its own tolerance (ceres_ratio); BM_BandedToCeresCost and BM_CeresToBandedCost time
// each to the higher of the two final costs (ceres_ratio_equal_cost).
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <cmath>
#include <cstdlib>

#include "core/assets.h"
#include "grounding/compile.h"
#include "wholebody/wholebody.h"

namespace {

using namespace saki;

// Both solvers run to the same tolerances: SAKI's defaults, what Solve uses (set
// SAKI_COMPARE_TOLERANCE, e.g. 1e-6, to compare at another function tolerance).
wholebody::SolverOptions CompareOptions() {
  wholebody::SolverOptions o;
  o.parallel = false;  // one thread each: Ceres runs with num_threads = 1
  if (const char* tol = std::getenv("SAKI_COMPARE_TOLERANCE")) {
    o.function_tolerance = std::atof(tol);
    o.max_iterations = 500;
  }
  return o;
}

class WindowCost : public ceres::CostFunction {
 public:
  WindowCost(wholebody::Evaluator* evaluator, int k, int n, int rows, int blocks)
      : evaluator_(evaluator), k_(k) {
    set_num_residuals(rows);
    for (int j = 0; j < blocks; ++j) mutable_parameter_block_sizes()->push_back(n);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    evaluator_->EvaluateWindow(k_, parameters, residuals, jacobians);
    return true;
  }

 private:
  wholebody::Evaluator* evaluator_;
  int k_;
};

// The seeded problem of the cold benchmark's single candidate.
struct Seeded {
  robot::Model model = robot::Model::LoadMjcf(core::AssetPath("robots/ranger_nero.xml"));
  scene::Scene scene = scene::LoadScene(core::AssetPath("scenes/s4.scene.json"));
  wholebody::InvocationProblem ip;
  Seeded() {
    const assembly::Sequence seq =
        assembly::Assemble(scene, assembly::LoadGoal(core::AssetPath("goals/s4.goal.json")),
                           assembly::LoadSkillDirectory(core::AssetPath("skills")));
    const grounding::InvocationTargets targets =
        grounding::CompileSequence(seq, scene, skill::LoadObjectModels(core::AssetPath("objects")))
            .invocations.front();
    const Eigen::VectorXd z0 = model.HomeConfiguration();
    const Eigen::Vector2d to = targets.anchors.a.head<2>() - z0.head<2>();
    ip = wholebody::BuildInvocationProblem(model, targets, scene, z0, std::atan2(to.y(), to.x()));
    wholebody::SeedSequentially(&ip.problem, {});
  }
};

// Ceres on the seeded problem from x (the packed start); the timed part is ceres::Solve alone
// when `state` is given (building the problem is paused).
// `max_iterations` < 0: the compared options' limit.
ceres::Solver::Summary SolveWithCeres(const Seeded& s, wholebody::Evaluator& evaluator,
                                      Eigen::VectorXd* x, benchmark::State* state = nullptr,
                                      int max_iterations = -1) {
  const wholebody::Problem& P = s.ip.problem;
  const wholebody::SolverOptions ours = CompareOptions();
  const int n = P.n(), K = P.K();
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (int k = 0; k < K; ++k) {
    const int rows = evaluator.WindowRows(k);
    if (rows == 0) continue;
    const int first = std::max(0, k - 2);
    std::vector<double*> blocks;
    for (int j = first; j <= k; ++j) blocks.push_back(x->data() + j * n);
    problem.AddResidualBlock(
        new WindowCost(&evaluator, k, n, rows, static_cast<int>(blocks.size())), nullptr, blocks);
  }
  for (int k = 0; k < K; ++k) {
    double* block = x->data() + k * n;
    if (!problem.HasParameterBlock(block)) continue;
    if (k < P.fixed_prefix) {
      problem.SetParameterBlockConstant(block);
      continue;
    }
    for (int i = 0; i < n; ++i) {
      problem.SetParameterLowerBound(block, i, s.model.lower()[P.dofs[i]]);
      problem.SetParameterUpperBound(block, i, s.model.upper()[P.dofs[i]]);
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.function_tolerance = ours.function_tolerance;
  options.gradient_tolerance = ours.gradient_tolerance;
  options.parameter_tolerance = ours.step_tolerance;
  options.max_num_iterations = max_iterations >= 0 ? max_iterations : ours.max_iterations;
  options.initial_trust_region_radius = 1.0 / ours.initial_lambda;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  if (state != nullptr) state->ResumeTiming();
  ceres::Solve(options, &problem, &summary);
  benchmark::DoNotOptimize(x->data());
  return summary;
}

void BM_CeresCanDisposal(benchmark::State& state) {
  const Seeded s;
  wholebody::Evaluator evaluator(s.ip.problem);
  const Eigen::VectorXd x0 = evaluator.Pack(s.ip.problem.z_init);
  ceres::Solver::Summary summary;
  for (auto _ : state) {
    state.PauseTiming();
    Eigen::VectorXd x = x0;
    summary = SolveWithCeres(s, evaluator, &x, &state);
  }
  state.counters["cost"] = summary.final_cost;
  state.counters["iterations"] = static_cast<double>(summary.iterations.size());
  state.counters["converged"] = summary.termination_type == ceres::CONVERGENCE;
}
BENCHMARK(BM_CeresCanDisposal)->Unit(benchmark::kMillisecond);

void BM_BandedCanDisposal(benchmark::State& state) {
  const Seeded s;
  wholebody::BandedSolver solver(s.ip.problem);
  const Eigen::VectorXd x0 = solver.evaluator().Pack(s.ip.problem.z_init);
  wholebody::SolverReport report;
  for (auto _ : state) {
    Eigen::VectorXd x = x0;
    report = solver.Solve(&x, CompareOptions());
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["cost"] = report.final_cost;
  state.counters["iterations"] = report.iterations;
}
BENCHMARK(BM_BandedCanDisposal)->Unit(benchmark::kMillisecond);

// The comparison at equal cost, a time-to-target one: each solver to its own tolerance ends at a
// different cost, so the target is the higher of the two final costs plus 1 %, and each solver is
// stopped after the fewest iterations that bring it there (the one that ends higher runs to its
// end). Before the finger pads joined the collision model (2026-12-23) SAKI ended lower and Ceres
// ran to its end; since, Ceres ends lower (2.82 against 3.23) and is the one stopped early.
struct EqualCost {
  double ceres_final = 0, banded_final = 0, target = 0;
  int ceres_iterations = 0;  // Ceres's fewest iterations to the target
};
EqualCost EqualCostTarget(const Seeded& s, wholebody::Evaluator& evaluator,
                          wholebody::BandedSolver& solver, const Eigen::VectorXd& x0) {
  EqualCost e;
  Eigen::VectorXd xc = x0, xb = x0;
  const ceres::Solver::Summary ceres = SolveWithCeres(s, evaluator, &xc);
  e.ceres_final = ceres.final_cost;
  e.banded_final = solver.Solve(&xb, CompareOptions()).final_cost;
  e.target = 1.01 * std::max(e.ceres_final, e.banded_final);
  e.ceres_iterations = static_cast<int>(ceres.iterations.size()) - 1;
  for (const ceres::IterationSummary& it : ceres.iterations) {  // iteration 0: the start
    if (it.cost <= e.target) {
      e.ceres_iterations = it.iteration;
      break;
    }
  }
  return e;
}

// The seeded problem with both solvers and the equal-cost target.
struct EqualCostCase {
  Seeded s;
  wholebody::Evaluator evaluator{s.ip.problem};
  Eigen::VectorXd x0 = evaluator.Pack(s.ip.problem.z_init);
  wholebody::BandedSolver solver{s.ip.problem};
  EqualCost e = EqualCostTarget(s, evaluator, solver, x0);
};

void BM_BandedToCeresCost(benchmark::State& state) {
  EqualCostCase c;
  auto& [s, evaluator, x0, solver, e] = c;
  wholebody::SolverOptions options = CompareOptions();
  wholebody::SolverReport report;
  for (int iterations = 1; iterations <= CompareOptions().max_iterations; ++iterations) {
    options.max_iterations = iterations;
    Eigen::VectorXd x = x0;
    report = solver.Solve(&x, options);
    if (report.final_cost <= e.target || report.converged) break;
  }
  for (auto _ : state) {
    Eigen::VectorXd x = x0;
    report = solver.Solve(&x, options);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["cost"] = report.final_cost;
  state.counters["target"] = e.target;
  state.counters["iterations"] = report.iterations;
  state.counters["reached"] = report.final_cost <= e.target;
}
BENCHMARK(BM_BandedToCeresCost)->Unit(benchmark::kMillisecond);

void BM_CeresToBandedCost(benchmark::State& state) {
  EqualCostCase c;
  auto& [s, evaluator, x0, solver, e] = c;
  ceres::Solver::Summary summary;
  for (auto _ : state) {
    state.PauseTiming();
    Eigen::VectorXd x = x0;
    summary = SolveWithCeres(s, evaluator, &x, &state, e.ceres_iterations);
  }
  state.counters["cost"] = summary.final_cost;
  state.counters["target"] = e.target;
  state.counters["iterations"] = static_cast<double>(summary.iterations.size()) - 1;
  state.counters["reached"] = summary.final_cost <= e.target;
}
BENCHMARK(BM_CeresToBandedCost)->Unit(benchmark::kMillisecond);

}  // namespace
