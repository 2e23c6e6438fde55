#include <CLI/CLI.hpp>

#include <cstdio>
#include <stdexcept>

#include "cli/commands.h"
#include "core/assets.h"
#include "robot/check.h"

namespace saki::cli {

void AddRobotCommands(CLI::App& app) {
  CLI::App* robot = app.add_subcommand("robot", "Robot description tools");
  robot->require_subcommand(1);
  CLI::App* check = robot->add_subcommand(
      "check",
      "Compare robot::Model's kinematics with MuJoCo's and its Jacobians with finite differences "
      "on random configurations; exit 1 when any disagreement exceeds the tolerance");
  struct Options {
    int samples = 1000;
    std::uint64_t seed = 0;
    double tolerance = 1e-8;
    std::string mjcf;
  };
  auto options = std::make_shared<Options>();
  options->mjcf = core::AssetPath("robots/ranger_nero.xml").string();
  check->add_option("--samples", options->samples, "Random configurations")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  check->add_option("--seed", options->seed, "Random seed")->capture_default_str();
  check->add_option("--tolerance", options->tolerance, "Largest acceptable disagreement")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  check->add_option("--robot", options->mjcf, "Robot MJCF file")->capture_default_str();
  check->callback([options] {
    const robot::KinematicsCheck r =
        robot::CheckKinematics(options->mjcf, options->samples, options->seed);
    std::printf("robot check: %s, %d configurations, %d frames\n", options->mjcf.c_str(), r.samples,
                r.frames);
    std::printf("  pose vs MuJoCo:                    %.3e  (%s)\n", r.pose_vs_mujoco,
                r.pose_frame.c_str());
    std::printf("  Jacobian vs MuJoCo:                %.3e  (%s)\n", r.jacobian_vs_mujoco,
                r.jacobian_frame.c_str());
    std::printf("  Jacobian vs finite differences:    %.3e  (%s)\n",
                r.jacobian_vs_finite_differences, r.finite_difference_frame.c_str());
    std::printf("  collision geoms vs MuJoCo (%2d):    %.3e  (%s)\n", r.collision_geoms,
                r.collision_vs_mujoco, r.collision_geom.c_str());
    const bool ok = r.worst() <= options->tolerance;
    std::printf("%s: largest disagreement %.3e %s tolerance %.1e\n", ok ? "OK" : "FAILED",
                r.worst(), ok ? "<=" : ">", options->tolerance);
    if (!ok) throw CLI::RuntimeError(1);
  });
}

}  // namespace saki::cli
