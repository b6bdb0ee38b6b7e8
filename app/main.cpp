// cfid: contact formation identification from force/torque readings.
//
// Exit status: 0 on success, 2 on any bad input or usage (with one line `cfid: error: ...` on
// stderr), 3 on an internal error (a bug; please report it).

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "cfid/error.hpp"
#include "commands.hpp"
#include "error_line.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cfid: identify contact formations from force/torque readings", "cfid"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "cfid 0.1.0");
  cfid::app::AddHypothesizeCommand(app);
  cfid::app::AddCompileCommand(app);
  cfid::app::AddInspectCommand(app);
  cfid::app::AddIdentifyCommand(app);
  cfid::app::AddSimulateCommand(app);
  cfid::app::AddEvaluateCommand(app);
  cfid::app::AddBenchCommand(app);
  try {
    app.parse(argc, argv);
    // Output that never reached its destination (a full disk, a closed pipe) is a failure.
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      cfid::app::PrintErrorLine(2, "cannot write the output (standard output)");
      return 2;
    }
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    cfid::app::PrintErrorLine(2, std::string(e.what()) + " (see cfid --help)");
    return 2;
  } catch (const cfid::Error& e) {
    cfid::app::PrintErrorLine(2, e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    cfid::app::PrintErrorLine(2, "out of memory");
    return 2;
  } catch (const std::exception& e) {
    cfid::app::PrintErrorLine(3, e.what());
    return 3;
  }
}
