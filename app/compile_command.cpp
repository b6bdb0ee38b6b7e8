// cfid compile HYPOTHESES.json -o LIBRARY [--arithmetic exact|floating] [--dominant-share K]
//   [--jobs N] [--max-contacts N] [--max-generators N]; under mpirun or srun, the formations are
//   shared among the MPI ranks.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include <unistd.h>

#include "cfid/io/hypotheses.hpp"
#include "cfid/offline/library.hpp"
#include "commands.hpp"
#include "common/file_io.hpp"
#include "mpi_compile.hpp"

namespace cfid::app {
namespace {

// The largest values --max-contacts and --max-generators accept, far beyond any formation whose
// conversion could finish.
constexpr std::size_t kMaxContactsLimit = 1u << 20;
constexpr std::size_t kMaxGeneratorsLimit = 1u << 24;

struct CompileArgs {
  std::string hypotheses;
  std::string output;
  Arithmetic arithmetic = Arithmetic::kExact;
  double dominant_share = kDefaultDominantShare;
  unsigned jobs = 1;
  std::size_t max_contacts = kDefaultMaxContacts;
  std::size_t max_generators = kDefaultMaxGenerators;
};

// Every core the machine has, as the default --jobs (one when the count is unknown).
unsigned AllCores() { return std::max(1u, std::thread::hardware_concurrency()); }

// --jobs as the decimal digits of a number from 1 to 65536 (CLI11 alone would take 0, and
// wrap -1 to a huge unsigned value).
CLI::Validator JobsValidator() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        const bool digits = !value.empty() && value.size() <= 5 &&
                            value.find_first_not_of("0123456789") == std::string::npos;
        if (digits && std::stoul(value) >= 1 && std::stoul(value) <= 65536) return "";
        return "expected a whole number of jobs from 1 to 65536, got '" + value + "'";
      },
      "JOBS");
}

// Progress on stderr, only once a compile has run for a while, at most twice a second.
class Progress {
 public:
  void operator()(std::size_t done, std::size_t total, const std::string& name) {
    const double elapsed = Seconds();
    if (elapsed < kQuietSeconds || (done < total && elapsed - last_ < kInterval)) return;
    last_ = elapsed;
    shown_ = true;
    std::fprintf(stderr, "%scfid: compiled %zu/%zu hypotheses (%.1f s, last: %s)%s", tty_ ? "\r" : "",
                 done, total, elapsed, name.c_str(), tty_ ? "\033[K" : "\n");
    std::fflush(stderr);
  }
  ~Progress() {
    if (shown_ && tty_) std::fputc('\n', stderr);
  }

 private:
  static constexpr double kQuietSeconds = 1.0;
  static constexpr double kInterval = 0.5;
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = 0;
  bool shown_ = false;
  bool tty_ = isatty(STDERR_FILENO) != 0;
};

void RunCompile(const CompileArgs& args) {
  auto progress = std::make_shared<Progress>();
  CompileOptions options;
  options.arithmetic = args.arithmetic;
  options.dominant_share = args.dominant_share;
  options.jobs = args.jobs;
  options.max_contacts = args.max_contacts;
  options.max_generators = args.max_generators;
  options.progress = [progress](std::size_t done, std::size_t total, const std::string& name) {
    (*progress)(done, total, name);
  };
  if (StartedByMpiLauncher()) {
    CompileOnMpiRanks(args.hypotheses, args.output, options);
    return;
  }
  const std::vector<ContactFormation> hypotheses = LoadHypotheses(args.hypotheses);
  internal::CheckWritableBeside(args.output);  // before the compile's minutes, not after
  const Library library = CompileLibrary(hypotheses, options);
  library.Save(args.output);
}

}  // namespace

void AddCompileCommand(CLI::App& app) {
  auto args = std::make_shared<CompileArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compile", "Convert every hypothesis's contact wrench cone to face form (exact by default)");
  cmd->add_option("hypotheses", args->hypotheses, "Hypotheses file (cfid-hypotheses/1 JSON)")
      ->required();
  cmd->add_option("-o,--output", args->output, "Library file to write (atomically)")->required();
  auto arithmetic = std::make_shared<std::string>("exact");
  cmd->add_option("--arithmetic", *arithmetic,
                  "exact (GMP rationals, default) or floating (double, checked)")
      ->check(CLI::IsMember({"exact", "floating"}));
  cmd->add_option("--dominant-share", args->dominant_share,
                  "The identifier's dominant-contact cones: the share of the dominant contact's "
                  "normal force the others bear at most, in (0, 1]")
      ->default_val(args->dominant_share);
  CLI::Option* jobs = cmd->add_option("-j,--jobs", args->jobs,
                                      "Formations compiled at once, each in its own process (default: every "
                                      "core). Under MPI each rank compiles on one core: start one rank per core")
                          ->check(JobsValidator());
  // CLI::Range also refuses "-1", which CLI11 wraps to a huge unsigned value.
  cmd->add_option("--max-contacts", args->max_contacts,
                  "Refuse a formation of more contacts (each adds a dominant-contact cone to convert)")
      ->default_val(args->max_contacts)
      ->check(CLI::Range(std::size_t{1}, kMaxContactsLimit));
  cmd->add_option("--max-generators", args->max_generators,
                  "Refuse a formation of more cone generators (pyramid sides summed over its contacts): "
                  "K generators make of the order of K^2 facets at most")
      ->default_val(args->max_generators)
      ->check(CLI::Range(std::size_t{1}, kMaxGeneratorsLimit));
  cmd->callback([args, arithmetic, jobs] {
    args->arithmetic = *arithmetic == "exact" ? Arithmetic::kExact : Arithmetic::kFloating;
    // Under MPI the default is one job per rank; a --jobs given there is refused.
    if (jobs->count() == 0) args->jobs = StartedByMpiLauncher() ? 1 : AllCores();
    RunCompile(*args);
  });
}

}  // namespace cfid::app
