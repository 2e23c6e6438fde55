#pragma once

namespace CLI {
class App;
}

namespace saki::cli {

/// Each adds its subcommand(s) to the `saki` program. The work is done by the library modules;
/// these only parse options, call them and print.
void AddRobotCommands(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddSimCommand(CLI::App& app);
void AddSkillCommands(CLI::App& app);
void AddPlanCommands(CLI::App& app);
void AddFormatCommands(CLI::App& app);
void AddRunCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddLogCommand(CLI::App& app);
void AddPerceptionCommands(CLI::App& app);

}  // namespace saki::cli
