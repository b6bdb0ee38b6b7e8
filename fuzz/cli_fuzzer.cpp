// Fuzz target: the command line of each subcommand, run in-process by cfid::app::Run, the whole of
// main(). The input is
//   byte 0           the subcommand (hypothesize, compile, inspect, identify, simulate, evaluate)
//   up to a NUL      its arguments, one per line
//   after the NUL    the bytes of the file `in`, which the arguments may name
// Arguments may also name the bundled files, example files copied into a work folder at start-up
// with a library and a simulation made from them (kBundled). Run returning 3 (an internal error)
// or anything escaping it is a finding; 0 and 2 (one `cfid: error:` line) are fine.
//
// So that an execution stays fast, writes nothing outside the work folder and never ends the
// process, inputs are refused (return -1: not added to the corpus) that
//   - contain '/' in an argument (every path is a file of the work folder),
//   - read standard input (`-`), run gnuplot (--plot) or fork compile jobs (-j, --jobs),
//   - hold a number with an integer part of two or more digits or a positive exponent, anywhere
//     (resolutions, trials, pyramid sides stay small);
// compile gets --jobs 1, and identify, evaluate and simulate a small --samples (and
// --solid-angle-directions) or --trials unless the arguments give their own. `cfid bench` is
// left out: it times for seconds by design.
// MPI is never entered: the launcher's variables are cleared at start-up (StartedByMpiLauncher),
// so the std::exit in mpi_compile.cpp is unreachable.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include "fuzz_support.hpp"
#include "run.hpp"

namespace {

namespace fs = std::filesystem;

// Work-folder name and where it comes from (relative to examples/), or "" for the files made at
// start-up.
struct Bundled {
  const char* name;
  const char* example;
};
constexpr Bundled kBundled[] = {
    {"hyp.json", "paper/hypotheses.json"},
    {"sensor.json", "paper/sensor-vertex-face.json"},
    {"sensor-gaussian.json", "evaluation/plate/sensor-gaussian.json"},
    {"reading.csv", "paper/reading-vertex-face.csv"},
    {"scene.json", "scenes/block-on-plate.json"},
    {"lib.cfid", ""},
    {"readings.csv", ""},
    {"truth.csv", ""},
};
constexpr const char* kInputFile = "in";

// Removed when the fuzzer exits (libFuzzer ends a timed run with exit(), which runs static
// destructors); a crashing run leaves them, beside its reproducer.
struct Folders {
  Folders(const Folders&) = delete;
  Folders& operator=(const Folders&) = delete;
  explicit Folders(const fs::path& root_path) : root(root_path), bundle(root_path / "bundle"), work(root_path / "work") {}
  ~Folders() {
    std::error_code ignored;
    fs::remove_all(root, ignored);
  }
  fs::path root;
  fs::path bundle;  // the bundled files, never written after start-up
  fs::path work;    // the current directory: links to the bundle, and what a command writes
};

const Folders& TheFolders() {
  static const Folders folders([] {
    std::string root = (fs::temp_directory_path() / "cfid-cli-fuzzer-XXXXXX").string();
    if (mkdtemp(root.data()) == nullptr) std::abort();
    return fs::path(root);
  }());
  return folders;
}

int RunCfid(std::vector<std::string> args) {
  args.insert(args.begin(), "cfid");
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  return cfid::app::Run(static_cast<int>(args.size()), argv.data());
}

// The work folder as start-up left it: links to the bundled files and nothing else (a command
// may have renamed an output over a link, or made files and folders).
void ResetWorkFolder() {
  const Folders& f = TheFolders();
  std::set<std::string> linked;
  for (const fs::directory_entry& entry : fs::directory_iterator(f.work)) {
    const std::string name = entry.path().filename().string();
    bool bundled = false;
    for (const Bundled& b : kBundled) bundled = bundled || name == b.name;
    if (bundled && entry.is_symlink()) {
      linked.insert(name);
    } else {
      fs::remove_all(entry.path());
    }
  }
  for (const Bundled& b : kBundled) {
    if (linked.count(b.name) == 0) fs::create_symlink(f.bundle / b.name, f.work / b.name);
  }
}

void MakeBundle() {
  const Folders& f = TheFolders();
  fs::create_directories(f.bundle);
  fs::create_directories(f.work);
  for (const Bundled& b : kBundled) {
    if (*b.example != '\0') fs::copy_file(cfid::fuzz::ExampleFile(b.example), f.bundle / b.name);
  }
  const std::string hyp = (f.bundle / "hyp.json").string();
  const std::string sim = (f.bundle / "sim").string();
  if (RunCfid({"compile", hyp, "-o", (f.bundle / "lib.cfid").string(), "--jobs", "1"}) != 0 ||
      RunCfid({"simulate", hyp, "--sensor", (f.bundle / "sensor.json").string(), "-o", sim, "--trials", "8"}) != 0) {
    std::abort();
  }
  fs::rename(fs::path(sim) / "readings.csv", f.bundle / "readings.csv");
  fs::rename(fs::path(sim) / "truth.csv", f.bundle / "truth.csv");
  fs::remove_all(sim);
  if (chdir(f.work.c_str()) != 0) std::abort();
  ResetWorkFolder();
}

bool StartsWith(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

// An integer part of two or more digits, a positive exponent or a hexadecimal, binary or octal
// prefix: what could make a count (rotation levels, trials, pyramid sides, lag) large.
bool HasLargeNumber(const std::string& text) {
  const auto digit = [&](std::size_t k) { return k < text.size() && text[k] >= '0' && text[k] <= '9'; };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (digit(i) && digit(i + 1) && (i == 0 || (text[i - 1] != '.' && !digit(i - 1)))) return true;
    if ((text[i] == 'e' || text[i] == 'E') && i > 0 && (digit(i - 1) || text[i - 1] == '.')) {
      const std::size_t k = i + 1 + (i + 1 < text.size() && text[i + 1] == '+');
      if (digit(k) && text[k] != '0') return true;
    }
    if (text[i] == '0' && i + 1 < text.size() && std::string("xXbBoO").find(text[i + 1]) != std::string::npos) {
      return true;
    }
  }
  return false;
}

bool Refused(const std::string& arg) {
  return arg.find('/') != std::string::npos || arg == "-" || (arg.size() >= 2 && arg.substr(arg.size() - 2) == "=-") ||
         StartsWith(arg, "--plot") || StartsWith(arg, "-j") || StartsWith(arg, "--jobs");
}

bool AnyStartsWith(const std::vector<std::string>& args, const char* prefix) {
  for (const std::string& arg : args) {
    if (StartsWith(arg, prefix)) return true;
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) unsetenv(name);
  MakeBundle();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kCommands[] = {"hypothesize", "compile", "inspect", "identify", "simulate", "evaluate"};
  if (size == 0) return -1;
  const std::string input = cfid::fuzz::Bytes(data + 1, size - 1);
  if (HasLargeNumber(input)) return -1;
  const std::string command = kCommands[data[0] % (sizeof kCommands / sizeof kCommands[0])];
  const std::size_t nul = input.find('\0');
  const std::string arg_text = input.substr(0, nul);
  std::vector<std::string> args{command};
  for (std::size_t start = 0;;) {
    const std::size_t newline = arg_text.find('\n', start);
    args.push_back(arg_text.substr(start, newline == std::string::npos ? std::string::npos : newline - start));
    if (newline == std::string::npos) break;
    start = newline + 1;
  }
  for (const std::string& arg : args) {
    if (Refused(arg)) return -1;
  }
  if (command == "compile") args.insert(args.end(), {"--jobs", "1"});
  if (command == "identify" || command == "evaluate") {
    if (!AnyStartsWith(args, "--samples")) args.insert(args.begin() + 1, {"--samples", "16"});
    // Building the Identifier's solid angles was over half of an execution at the default.
    if (!AnyStartsWith(args, "--solid-angle-directions")) {
      args.insert(args.begin() + 1, {"--solid-angle-directions", "16"});
    }
  }
  if (command == "simulate" && !AnyStartsWith(args, "--trials")) args.insert(args.begin() + 1, {"--trials", "8"});

  std::ofstream(kInputFile, std::ios::binary) << (nul == std::string::npos ? "" : input.substr(nul + 1));
  const int status = RunCfid(args);
  ResetWorkFolder();
  if (status != 0 && status != 2) {
    std::fprintf(stderr, "cfid exited with status %d (an internal error)\n", status);
    std::abort();
  }
  return 0;
}
