#include "grounding/plots.h"

#include <array>
#include <string>
#include <vector>

#include "core/svg.h"

namespace saki::grounding {
namespace {

constexpr std::array<const char*, 6> kColors = {"#1f77b4", "#d62728", "#2ca02c",
                                                "#9467bd", "#ff7f0e", "#17becf"};

}  // namespace

core::PlotSeries FootprintOutline(const scene::Entity& e) {
  core::PlotSeries s;
  s.label = "";
  s.color = "#999999";
  s.width = 1.0;
  const Eigen::VectorXd& size = e.geometry.size;
  double hx = 0.05, hy = 0.05;
  if (e.geometry.shape == scene::Shape::kBox && size.size() == 3) {
    hx = 0.5 * size[0];
    hy = 0.5 * size[1];
  } else if (size.size() >= 1) {
    hx = hy = size[0];
  }
  const core::SE3& X = e.estimate.pose;
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{
           {-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}}) {
    const Eigen::Vector3d p = X * Eigen::Vector3d(u, v, 0.0);
    s.x.push_back(p.x());
    s.y.push_back(p.y());
  }
  return s;
}

void WriteTargetsPlot(const std::filesystem::path& file, const Targets& targets,
                      const scene::Scene& scene) {
  core::PlotPanel top{
      "Targets from above (grey: scene entities; o a, [] g)", "x [m]", "y [m]", {}, {}, {}, true};
  core::PlotPanel height{"Object height over progress", "s", "z [m]", {}, {}, {}, false};
  for (const scene::Entity& e : scene.entities()) top.series.push_back(FootprintOutline(e));
  for (std::size_t i = 0; i < targets.invocations.size(); ++i) {
    const InvocationTargets& t = targets.invocations[i];
    const std::string color = kColors[i % kColors.size()];
    core::PlotSeries object{t.invocation + " object", {}, {}, color, 2.0, false, false};
    core::PlotSeries tcp{t.invocation + " TCP", {}, {}, color, 1.0, true, false};
    core::PlotSeries z{t.invocation, {}, {}, color, 2.0, false, false};
    for (const TargetSample& s : t.samples) {
      object.x.push_back(s.position.x());
      object.y.push_back(s.position.y());
      z.x.push_back(s.s);
      z.y.push_back(s.position.z());
      if (!s.tcp.empty()) {
        tcp.x.push_back(s.tcp.front().position.x());
        tcp.y.push_back(s.tcp.front().position.y());
      }
    }
    top.series.push_back(object);
    top.series.push_back(tcp);
    top.series.push_back({"", {t.anchors.a.x()}, {t.anchors.a.y()}, color, 1.0, false, true});
    const double g = 0.03;  // the goal as a small square
    top.series.push_back({"",
                          {t.anchors.g.x() - g, t.anchors.g.x() + g, t.anchors.g.x() + g,
                           t.anchors.g.x() - g, t.anchors.g.x() - g},
                          {t.anchors.g.y() - g, t.anchors.g.y() - g, t.anchors.g.y() + g,
                           t.anchors.g.y() + g, t.anchors.g.y() - g},
                          color,
                          1.5,
                          false,
                          false});
    height.series.push_back(z);
    if (targets.invocations.size() == 1) {
      height.markers = {t.s_lift_end, t.s_interaction_start};
      height.marker_labels = {"s_L", "s_I"};
    }
  }
  core::WriteSvg(file, {top, height}, 900, 420);
}

}  // namespace saki::grounding
