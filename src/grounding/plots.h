#pragma once

#include <filesystem>

#include "core/svg.h"
#include "grounding/targets.h"
#include "scene/scene.h"

namespace saki::grounding {

/// An entity's footprint seen from above (its box, or a round entity's bounding square), grey.
core::PlotSeries FootprintOutline(const scene::Entity& e);

/// Writes an SVG of grounded targets for inspection: a top view (world x, y, equal scale) with the
/// scene's entity footprints, each invocation's object path, its TCP path (dashed) and its anchors
/// a (circle) and g (square); and each invocation's object height over progress s with its s_L and
/// s_I. Throws saki::Error naming the file if it cannot be written.
void WriteTargetsPlot(const std::filesystem::path& file, const Targets& targets,
                      const scene::Scene& scene);

}  // namespace saki::grounding
