// m2r: the command-line tool. Exit codes: 0 success, 2 bad input (files, flags, values), 1 internal error.
#include <filesystem>
#include <iostream>

#include "cli_common.hpp"
#include "m2r/topology/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{"m2r: models, checks and plans mobile modular self-reconfigurable robots (M2rBot kind)"};
  app.require_subcommand(1, 1);
  app.set_version_flag("--version", "m2r 0.1.0");
  int exit_code = 0;
  m2r::cli::addValidateCommand(app, exit_code);
  m2r::cli::addKinematicsCommand(app, exit_code);
  m2r::cli::addExportCommand(app, exit_code);
  m2r::cli::addDrawCommand(app, exit_code);
  m2r::cli::addModelCommand(app, exit_code);
  m2r::cli::addCheckCommand(app, exit_code);
  m2r::cli::addBenchCommand(app, exit_code);
  m2r::cli::addPaperCommand(app, exit_code);
  m2r::cli::addEnumerateCommand(app, exit_code);
  m2r::cli::addReplayCommand(app, exit_code);
  m2r::cli::addPlanCommand(app, exit_code);
  m2r::cli::addDocksCommand(app, exit_code);
  m2r::cli::addSimulateCommand(app, exit_code);
  m2r::cli::addWorldCommand(app, exit_code);
  m2r::cli::addViewCommand(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help / the parse error
    return code == 0 ? 0 : 2;
  } catch (const m2r::InputError& e) {
    std::cerr << "m2r: error: " << e.what() << std::endl;
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that the system refuses (no such folder, a file in the way, a name too long,
    // no permission): the user's to fix, like any other bad input. The readers and writers of m2r report
    // these themselves as InputError; this catches what a library call reports on its own.
    std::cerr << "m2r: error: " << e.path1().string() << ": " << e.code().message() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "m2r: internal error: " << e.what() << std::endl;
    return 1;
  }
  return exit_code;
}
