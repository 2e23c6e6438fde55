#include "execution/log_plot.h"

#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/svg.h"

namespace saki::execution {
namespace {

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                         "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

}  // namespace

std::vector<std::filesystem::path> PlotRunLog(const std::filesystem::path& log,
                                              const std::filesystem::path& dir) {
  std::ifstream in(log);
  SAKI_THROW_UNLESS(in.good(), log.string() + ": cannot read the run log");
  std::map<std::string, core::PlotSeries> est_x, est_y, est_top;
  auto series = [](const char* label, const char* color, double width, bool dashed, bool points) {
    core::PlotSeries s;
    s.label = label;
    s.color = color;
    s.width = width;
    s.dashed = dashed;
    s.points = points;
    return s;
  };
  core::PlotSeries target_x = series("final target x", "#000000", 2.0, false, false);
  core::PlotSeries target_y = series("final target y", "#000000", 2.0, true, false);
  core::PlotSeries latency = series("replan [ms]", "#d62728", 1.0, false, true);
  core::PlotSeries base = series("base", "#555555", 1.5, false, false);
  std::map<std::string, core::PlotSeries> tcp_top, tcp_z;
  std::vector<double> replans;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    try {
      const nlohmann::json r = nlohmann::json::parse(line);
      const std::string type = r.at("type");
      const double t = r.at("time").is_null() ? 0.0 : r.at("time").get<double>();
      if (type == "estimate") {
        const std::string id = r.at("entity");
        const auto& p = r.at("position");
        est_x[id].x.push_back(t);
        est_x[id].y.push_back(p.at(0));
        est_y[id].x.push_back(t);
        est_y[id].y.push_back(p.at(1));
        est_top[id].x.push_back(p.at(0));
        est_top[id].y.push_back(p.at(1));
      } else if (type == "promotion" && r.contains("final_target")) {
        const auto& f = r.at("final_target");
        target_x.x.push_back(t);
        target_x.y.push_back(f.at(0));
        target_y.x.push_back(t);
        target_y.y.push_back(f.at(1));
      } else if (type == "solve_result" && r.value("kind", "") == "replan") {
        latency.x.push_back(t);
        latency.y.push_back(r.at("ms"));
        replans.push_back(t);
      } else if (type == "state") {
        const auto& b = r.at("base");
        base.x.push_back(b.at(0));
        base.y.push_back(b.at(1));
        for (const auto& [key, value] : r.items()) {
          if (key.rfind("tcp_", 0) != 0) continue;
          tcp_top[key].x.push_back(value.at(0));
          tcp_top[key].y.push_back(value.at(1));
          tcp_z[key].x.push_back(t);
          tcp_z[key].y.push_back(value.at(2));
        }
      }
    } catch (const std::exception& e) {
      throw Error(log.string() + ": line " + std::to_string(number) + ": " + e.what());
    }
  }
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> files;

  core::PlotPanel x_panel;
  x_panel.title = "Estimates (x) and the final object target of each promoted plan";
  x_panel.x_label = "time [s]";
  x_panel.y_label = "x [m]";
  core::PlotPanel y_panel;
  y_panel.title = "Estimates (y) and the final object target";
  y_panel.x_label = "time [s]";
  y_panel.y_label = "y [m]";
  int c = 0;
  for (auto& [id, s] : est_x) {
    s.label = id;
    s.color = kColors[c % 8];
    est_y[id].label = id;
    est_y[id].color = kColors[c % 8];
    x_panel.series.push_back(s);
    y_panel.series.push_back(est_y[id]);
    ++c;
  }
  x_panel.series.push_back(target_x);
  y_panel.series.push_back(target_y);
  core::PlotPanel l_panel;
  l_panel.title = "Replan latency";
  l_panel.x_label = "time [s]";
  l_panel.y_label = "ms";
  l_panel.series.push_back(latency);
  for (core::PlotPanel* p : {&x_panel, &y_panel, &l_panel}) {
    p->markers = replans;
    p->marker_labels.assign(replans.size(), "");
  }
  files.push_back(dir / "visual_update.svg");
  core::WriteSvg(files.back(), {x_panel, y_panel, l_panel});

  core::PlotPanel top;
  top.title = "Base and TCP paths from above, entity estimates";
  top.x_label = "x [m]";
  top.y_label = "y [m]";
  top.equal_aspect = true;
  top.series.push_back(base);
  c = 0;
  for (auto& [key, s] : tcp_top) {
    s.label = key;
    s.color = kColors[(c + 1) % 8];
    top.series.push_back(s);
    tcp_z[key].label = key;
    tcp_z[key].color = kColors[(c + 1) % 8];
    ++c;
  }
  for (auto& [id, s] : est_top) {
    s.label = id;
    s.points = true;
    s.color = "#7f7f7f";
    top.series.push_back(s);
  }
  core::PlotPanel heights;
  heights.title = "TCP heights";
  heights.x_label = "time [s]";
  heights.y_label = "z [m]";
  for (auto& [key, s] : tcp_z) heights.series.push_back(s);
  files.push_back(dir / "paths.svg");
  core::WriteSvg(files.back(), {top, heights}, 900, 420);
  return files;
}

}  // namespace saki::execution
