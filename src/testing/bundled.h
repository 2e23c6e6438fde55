#pragma once

#include <string>

#include "core/assets.h"
#include "robot/model.h"

namespace saki::testing {

/// The bundled robot description (assets/robots/ranger_nero.xml).
inline std::string BundledRobotPath() { return core::AssetPath("robots/ranger_nero.xml"); }

/// The bundled robot, loaded once per test binary.
inline const robot::Model& BundledRobot() {
  static const robot::Model model = robot::Model::LoadMjcf(BundledRobotPath());
  return model;
}

}  // namespace saki::testing
