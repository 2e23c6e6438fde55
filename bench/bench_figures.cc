#include "bench/bench_figures.h"

#include <utility>

namespace saki::bench {

std::vector<Figure> Figures(const std::map<std::string, Median>& medians) {
  std::vector<Figure> figures;
  auto time_ns = [&](const std::string& name) {
    const auto it = medians.find(name);
    return it == medians.end() ? -1.0 : it->second.real_time_ns;
  };
  auto rate = [&](const std::string& name) {
    const auto it = medians.find(name);
    if (it == medians.end()) return -1.0;
    const auto c = it->second.counters.find("items_per_second");
    return c == it->second.counters.end() ? -1.0 : c->second;
  };
  const double ours = time_ns("BM_TcpPoseAndJacobian");
  const double mujoco = time_ns("BM_MuJoCoKinematicsAndJacSite");
  if (ours > 0) figures.push_back({"fk_jacobian_tcp", ours / 1000.0, "us"});
  if (mujoco > 0) figures.push_back({"mujoco_kinematics_jacsite", mujoco / 1000.0, "us"});
  if (ours > 0 && mujoco > 0)
    figures.push_back({"fk_jacobian_speedup_vs_mujoco", mujoco / ours, "x"});
  if (rate("BM_MjStepEmptyWorld") > 0) {
    figures.push_back({"mj_step_empty_world", rate("BM_MjStepEmptyWorld"), "steps/s"});
  }
  if (rate("BM_ControlledStepEmptyWorld") > 0) {
    figures.push_back(
        {"controlled_step_empty_world", rate("BM_ControlledStepEmptyWorld"), "steps/s"});
  }
  if (time_ns("BM_GroundL1") > 0)
    figures.push_back({"ground_l1_sequence", time_ns("BM_GroundL1") / 1e3, "us"});
  if (time_ns("BM_RetargetCanDisposal") > 0) {
    figures.push_back({"retarget_can_disposal", time_ns("BM_RetargetCanDisposal") / 1e3, "us"});
  }
  auto counter = [&](const std::string& name, const std::string& key) {
    const auto it = medians.find(name);
    if (it == medians.end()) return -1.0;
    const auto c = it->second.counters.find(key);
    return c == it->second.counters.end() ? -1.0 : c->second;
  };
  if (time_ns("BM_WholebodyCold") > 0) {
    figures.push_back({"wholebody_cold_ms", time_ns("BM_WholebodyCold") / 1e6, "ms"});
  }
  if (time_ns("BM_WholebodyColdThreeCandidates") > 0) {
    figures.push_back({"wholebody_cold_three_candidates_ms",
                       time_ns("BM_WholebodyColdThreeCandidates") / 1e6, "ms"});
  }
  if (counter("BM_WholebodyWarm", "p99_ms") > 0) {
    figures.push_back({"wholebody_warm_p99_ms", counter("BM_WholebodyWarm", "p99_ms"), "ms"});
    figures.push_back({"wholebody_warm_mean_ms", time_ns("BM_WholebodyWarm") / 1e6, "ms"});
  }
  if (time_ns("BM_WholebodyBimanual") > 0) {
    figures.push_back({"wholebody_bimanual_ms", time_ns("BM_WholebodyBimanual") / 1e6, "ms"});
  }
  const double ceres = time_ns("BM_CeresCanDisposal"), banded = time_ns("BM_BandedCanDisposal");
  if (ceres > 0) {
    figures.push_back({"ceres_ms", ceres / 1e6, "ms"});
    figures.push_back({"ceres_cost", counter("BM_CeresCanDisposal", "cost"), ""});
    figures.push_back({"ceres_iterations", counter("BM_CeresCanDisposal", "iterations"), ""});
  }
  if (banded > 0) {
    figures.push_back({"wholebody_banded_ms", banded / 1e6, "ms"});
    figures.push_back({"wholebody_cost", counter("BM_BandedCanDisposal", "cost"), ""});
    figures.push_back({"wholebody_iterations", counter("BM_BandedCanDisposal", "iterations"), ""});
  }
  if (ceres > 0 && banded > 0) figures.push_back({"ceres_ratio", ceres / banded, "x"});
  // At equal cost: each solver stopped once within 1 % of the higher of the two final costs
  // (BM_BandedToCeresCost, BM_CeresToBandedCost); the ratio only when both got there.
  const double banded_to = time_ns("BM_BandedToCeresCost"),
               ceres_to = time_ns("BM_CeresToBandedCost");
  if (banded_to > 0) {
    figures.push_back({"wholebody_to_equal_cost_ms", banded_to / 1e6, "ms"});
    figures.push_back({"equal_cost_target", counter("BM_BandedToCeresCost", "target"), ""});
  }
  if (ceres_to > 0) {
    figures.push_back({"ceres_to_equal_cost_ms", ceres_to / 1e6, "ms"});
    figures.push_back(
        {"ceres_to_equal_cost_iterations", counter("BM_CeresToBandedCost", "iterations"), ""});
  }
  if (banded_to > 0 && ceres_to > 0 && counter("BM_BandedToCeresCost", "reached") > 0 &&
      counter("BM_CeresToBandedCost", "reached") > 0) {
    figures.push_back({"ceres_ratio_equal_cost", ceres_to / banded_to, "x"});
  }
  for (const auto& [args, suffix] :
       {std::pair{"102/10", "_k102_n10_us"}, std::pair{"200/17", "_k200_n17_us"}}) {
    const double factor = time_ns(std::string("BM_BandedFactor/") + args);
    const double solve = time_ns(std::string("BM_BandedSolve/") + args);
    if (factor > 0) figures.push_back({std::string("banded_factor") + suffix, factor / 1e3, "us"});
    if (solve > 0) figures.push_back({std::string("banded_solve") + suffix, solve / 1e3, "us"});
  }
  if (time_ns("BM_Retime200x17") > 0)
    figures.push_back({"retime_ms", time_ns("BM_Retime200x17") / 1e6, "ms"});
  return figures;
}

}  // namespace saki::bench
