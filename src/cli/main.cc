// saki: one program, one subcommand per stage. `saki --help` lists them.
// Exit status: 0 success, 1 an error in the input or a failed check (message on stderr),
// 2 a usage error, 3 an internal error.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "cli/commands.h"
#include "core/error.h"
#include "core/version.h"

int main(int argc, char** argv) {
  CLI::App app{"SAKI: skills from human video, assembled and executed by a mobile manipulator"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show every subcommand's help");
  app.add_subcommand("version", "Print the version")->callback([] {
    std::printf("saki %s\n", saki::kVersion);
  });
  saki::cli::AddRobotCommands(app);
  saki::cli::AddRenderCommand(app);
  saki::cli::AddSimCommand(app);
  saki::cli::AddSkillCommands(app);
  saki::cli::AddPlanCommands(app);
  saki::cli::AddFormatCommands(app);
  saki::cli::AddRunCommand(app);
  saki::cli::AddEvalCommand(app);
  saki::cli::AddLogCommand(app);
  saki::cli::AddPerceptionCommands(app);
  std::string known;
  bool is_command = false;
  for (const CLI::App* sub : app.get_subcommands({})) {
    known += " " + sub->get_name();
    is_command = is_command || (argc > 1 && sub->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !is_command) {
    std::fprintf(stderr, "saki: unknown command \"%s\"; commands:%s (saki --help)\n", argv[1],
                 known.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e
        .get_exit_code();  // a command's own verdict (e.g. a check that failed); already printed
  } catch (const CLI::ParseError& e) {
    // --help (exit 0) or a usage error: CLI11 prints it; usage errors exit 2.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const saki::Error& e) {
    std::fprintf(stderr, "saki: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saki: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
