#pragma once

#include <filesystem>
#include <vector>

namespace saki::execution {

/// Draws a run log (RunLog's JSON lines) as SVG into `dir`:
///  - visual_update.svg: the estimate → target → plan trace of the visual updates (paper Fig.
///    closed-loop-update): every entity's estimated x and y over time, the final object target of
///    every promoted plan, and each replan's latency, with the replans marked;
///  - paths.svg: the base and TCP paths from above with the entity estimates, and the TCP
///    heights over time.
/// Returns the files written. Throws saki::Error naming the log, its line and what is wrong on a
/// malformed record (a killed run's log is fine: every record before the kill is complete).
std::vector<std::filesystem::path> PlotRunLog(const std::filesystem::path& log,
                                              const std::filesystem::path& dir);

}  // namespace saki::execution
