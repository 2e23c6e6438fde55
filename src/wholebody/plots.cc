#include "wholebody/plots.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <string>

#include "core/error.h"
#include "core/svg.h"
#include "grounding/plots.h"

namespace saki::wholebody {
namespace {

constexpr std::array<const char*, 6> kColors = {"#1f77b4", "#d62728", "#2ca02c",
                                                "#9467bd", "#ff7f0e", "#17becf"};

}  // namespace

void WritePlanPlots(const std::filesystem::path& dir, const robot::Model& model,
                    const std::vector<InvocationPlan>& plans,
                    const std::vector<const grounding::InvocationTargets*>& targets,
                    const scene::Scene& scene) {
  SAKI_THROW_UNLESS(plans.size() == targets.size(), "WritePlanPlots: one target set per plan");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot create the plot folder: " + ec.message());

  core::PlotPanel base{"Base path from above (ticks: heading; grey: scene entities)",
                       "x [m]",
                       "y [m]",
                       {},
                       {},
                       {},
                       true};
  core::PlotPanel tcp_top{"TCP paths from above (solid) against their targets (dots)",
                          "x [m]",
                          "y [m]",
                          {},
                          {},
                          {},
                          true};
  core::PlotPanel tcp_z{"TCP height over plan time (solid) against the targets (dots)",
                        "t [s]",
                        "z [m]",
                        {},
                        {},
                        {},
                        false};
  for (const scene::Entity& e : scene.entities()) {
    base.series.push_back(grounding::FootprintOutline(e));
    tcp_top.series.push_back(grounding::FootprintOutline(e));
  }
  // Joints optimised by any plan, one panel each.
  std::set<int> joints;
  for (const InvocationPlan& p : plans) {
    for (const int d : p.problem.problem.dofs) {
      if (d >= 3) joints.insert(d);
    }
  }
  std::vector<core::PlotPanel> joint_panels;
  std::vector<int> joint_of_panel(joints.begin(), joints.end());
  for (const int d : joint_of_panel) {
    joint_panels.push_back({model.config_names()[d] + " against its limits (dashed)",
                            "t [s]",
                            "[rad]",
                            {},
                            {},
                            {},
                            false});
  }
  double offset = 0;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const InvocationPlan& p = plans[i];
    const std::string color = kColors[i % kColors.size()];
    const std::string& name = targets[i]->invocation;
    const robot::TimedPlan& plan = p.plan;
    core::PlotSeries path{name, {}, {}, color, 2.0, false, false};
    for (const Eigen::VectorXd& z : plan.z) {
      path.x.push_back(z[0]);
      path.y.push_back(z[1]);
    }
    base.series.push_back(path);
    const int step = std::max<int>(1, static_cast<int>(plan.z.size()) / 15);
    for (std::size_t k = 0; k < plan.z.size(); k += step) {
      const Eigen::VectorXd& z = plan.z[k];
      base.series.push_back({"",
                             {z[0], z[0] + 0.12 * std::cos(z[2])},
                             {z[1], z[1] + 0.12 * std::sin(z[2])},
                             color,
                             1.0,
                             false,
                             false});
    }
    // The TCP at the path samples against the goals' first points.
    const robot::FrameIndex tcp = model.arms()[p.problem.arm].tcp;
    core::PlotSeries tcp_xy{name + " TCP", {}, {}, color, 1.5, false, false};
    core::PlotSeries tcp_h{name, {}, {}, color, 1.5, false, false};
    core::PlotSeries goal_xy{"", {}, {}, color, 1.0, false, true};
    core::PlotSeries goal_h{"", {}, {}, color, 1.0, false, true};
    for (std::size_t k = 0; k < p.z.size(); ++k) {
      const Eigen::Vector3d x = model.Pose(tcp, p.z[k]).translation();
      const double t = offset + plan.t[p.plan_index[k]];
      tcp_xy.x.push_back(x.x());
      tcp_xy.y.push_back(x.y());
      tcp_h.x.push_back(t);
      tcp_h.y.push_back(x.z());
    }
    for (const FrameGoal& g : p.problem.problem.goals) {
      if (g.frame != tcp) continue;
      // Object goals target the object origin; draw where the TCP must be for it.
      Eigen::Vector3d at = g.target[0];
      if (g.term == Term::kObject) {
        const core::SE3 X = model.Pose(tcp, p.z[g.sample]);
        at += X.translation() - X * g.in_frame[0];
      }
      goal_xy.x.push_back(at.x());
      goal_xy.y.push_back(at.y());
      goal_h.x.push_back(offset + plan.t[p.plan_index[g.sample]]);
      goal_h.y.push_back(at.z());
    }
    tcp_top.series.push_back(tcp_xy);
    tcp_top.series.push_back(goal_xy);
    tcp_z.series.push_back(tcp_h);
    tcp_z.series.push_back(goal_h);
    for (std::size_t j = 0; j < joint_of_panel.size(); ++j) {
      const int d = joint_of_panel[j];
      core::PlotSeries q{j == 0 ? name : "", {}, {}, color, 1.5, false, false};
      for (std::size_t k = 0; k < plan.t.size(); ++k) {
        q.x.push_back(offset + plan.t[k]);
        q.y.push_back(plan.z[k][d]);
      }
      joint_panels[j].series.push_back(q);
    }
    tcp_z.markers.push_back(offset);
    tcp_z.marker_labels.push_back(name);
    offset += plan.duration();
  }
  for (std::size_t j = 0; j < joint_of_panel.size(); ++j) {
    const int d = joint_of_panel[j];
    for (const double limit : {model.lower()[d], model.upper()[d]}) {
      joint_panels[j].series.push_back(
          {"", {0.0, offset}, {limit, limit}, "#999999", 1.0, true, false});
    }
  }
  core::WriteSvg(dir / "base_path.svg", {base}, 900, 600);
  core::WriteSvg(dir / "tcp.svg", {tcp_top, tcp_z}, 900, 420);
  core::WriteSvg(dir / "joints.svg", joint_panels, 900, 170);
}

}  // namespace saki::wholebody
