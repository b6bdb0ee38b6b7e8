#include "run.hpp"

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "cfid/common/error.hpp"
#include "commands.hpp"
#include "error_line.hpp"

namespace cfid::app {

int Run(int argc, char** argv) {
  CLI::App app{"cfid: identify contact formations from force/torque readings", "cfid"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "cfid 0.1.0");
  AddHypothesizeCommand(app);
  AddCompileCommand(app);
  AddInspectCommand(app);
  AddIdentifyCommand(app);
  AddSimulateCommand(app);
  AddEvaluateCommand(app);
  AddBenchCommand(app);
  try {
    app.parse(argc, argv);
    // Output that never reached its destination (a full disk, a closed pipe) is a failure.
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      PrintErrorLine(2, "cannot write the output (standard output)");
      return 2;
    }
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    PrintErrorLine(2, std::string(e.what()) + " (see cfid --help)");
    return 2;
  } catch (const Error& e) {
    PrintErrorLine(2, e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    PrintErrorLine(2, "out of memory");
    return 2;
  } catch (const std::exception& e) {
    PrintErrorLine(3, e.what());
    return 3;
  }
}

}  // namespace cfid::app
