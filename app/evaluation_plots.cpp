#include "evaluation_plots.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "cfid/common/error.hpp"
#include "common/file_io.hpp"

namespace cfid::app {
namespace {

// A gnuplot string literal.
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n' || c == '\r') c = ' ';
    out += c;
  }
  return out + "\"";
}

// A tic label: gnuplot reads explicit tic labels as format strings, so '%' is doubled.
std::string Label(const std::string& name) {
  std::string out;
  for (char c : name) out += c == '%' ? std::string("%%") : std::string(1, c);
  return Quoted(out);
}

// A POSIX shell word.
std::string ShellQuoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string ConfusionScript(const Evaluation& e, const std::string& title, const std::string& terminal) {
  const std::size_t n = e.names.size();
  const int pixels = static_cast<int>(std::max<std::size_t>(480, 160 + 56 * n));
  std::ostringstream s;
  s << "set terminal " << terminal << " size " << pixels + 120 << "," << pixels << " font 'sans,10'\n"
    << "set termoption noenhanced\n"
    << "set title " << Quoted(title) << "\n"
    << "set xlabel 'identified as'\nset ylabel 'true formation'\n"
    << "set xrange [-0.5:" << n - 0.5 << "]\nset yrange [" << n - 0.5 << ":-0.5]\n"
    << "set cbrange [0:1]\nset cblabel 'share of the true formation'\n"
    << "set palette defined (0 'white', 1 '#2166ac')\nset size ratio -1\n"
    << "set tics scale 0\nset xtics rotate by 45 right\n";
  s << "set xtics (";
  for (std::size_t j = 0; j < n; ++j) s << (j ? ", " : "") << Label(e.names[j]) << " " << j;
  s << ")\nset ytics (";
  for (std::size_t j = 0; j < n; ++j) s << (j ? ", " : "") << Label(e.names[j]) << " " << j;
  s << ")\n$shares << EOD\n";
  for (std::size_t t = 0; t < n; ++t) {
    const double total = static_cast<double>(e.formations[t].readings);
    for (std::size_t p = 0; p < n; ++p) {
      s << (p ? " " : "") << (total > 0 ? static_cast<double>(e.confusion[t][p]) / total : 0.0);
    }
    s << "\n";
  }
  s << "EOD\n$counts << EOD\n";
  for (std::size_t t = 0; t < n; ++t) {
    for (std::size_t p = 0; p < n; ++p) {
      if (e.confusion[t][p] > 0) s << p << " " << t << " " << e.confusion[t][p] << "\n";
    }
  }
  s << "EOD\nplot $shares matrix with image notitle, "
       "$counts using 1:2:(sprintf('%d', $3)) with labels notitle\n";
  return s.str();
}

// Accuracy against mean confidence per bin (calibrated answers lie on the diagonal), for all
// readings and for the unambiguous ones, with the share of readings per bin as bars.
std::string ReliabilityScript(const Evaluation& e, const std::string& title, const std::string& terminal) {
  std::ostringstream s;
  s << "set terminal " << terminal << " size 640,560 font 'sans,10'\n"
    << "set termoption noenhanced\n"
    << "set title " << Quoted(title) << "\n"
    << "set xlabel 'confidence of the answer'\nset ylabel 'accuracy'\n"
    << "set y2label 'share of the readings'\nset y2tics\nset ytics nomirror\n"
    << "set xrange [0:1]\nset yrange [0:1]\nset y2range [0:1]\nset size ratio -1\n"
    << "set key top left\nset grid\nset style fill transparent solid 0.25 noborder\n";
  auto block = [&](const char* name, const Scores& scores) {
    s << "$" << name << " << EOD\n";
    const double binned = static_cast<double>(std::max<std::size_t>(1, scores.binned()));
    for (const CalibrationBin& b : scores.bins) {
      if (b.readings == 0) continue;
      const double n = static_cast<double>(b.readings);
      s << 0.5 * (b.min + b.max) << " " << b.confidence_sum / n << " "
        << static_cast<double>(b.correct) / n << " " << n / binned << " " << b.max - b.min << "\n";
    }
    s << "EOD\n";
  };
  block("all", e.pose.all);
  const bool rest = !e.ambiguous.empty();
  if (rest) block("rest", e.pose.unambiguous);
  char ece[128];
  std::snprintf(ece, sizeof ece, "all readings (ECE %.3f)", e.pose.all.expected_calibration_error);
  s << "plot $all using 1:4:5 axes x1y2 with boxes lc rgb '#999999' title 'share of the readings', "
    << "x with lines dt 2 lc rgb 'black' title 'calibrated', "
    << "$all using 2:3 with linespoints pt 7 lc rgb '#2166ac' title " << Quoted(ece);
  if (rest) {
    std::snprintf(ece, sizeof ece, "not ambiguous (ECE %.3f)", e.pose.unambiguous.expected_calibration_error);
    s << ", $rest using 2:3 with linespoints pt 5 lc rgb '#b2182b' title " << Quoted(ece);
  }
  s << "\n";
  return s.str();
}

// Runs gnuplot on `script` and writes what it draws to `path`, atomically.
void RunGnuplot(const std::string& script, const std::string& path, const std::string& what) {
  const char* tmpdir = std::getenv("TMPDIR");
  const std::string folder = tmpdir != nullptr && *tmpdir ? tmpdir : "/tmp";
  std::string script_path = folder + "/cfid-plot-XXXXXX";
  const int fd = mkstemp(script_path.data());
  CFID_THROW_UNLESS(fd >= 0, "--plot: cannot create a temporary file for the gnuplot script");
  std::string errors_path = folder + "/cfid-plot-errors-XXXXXX";
  const int errors_fd = mkstemp(errors_path.data());
  if (errors_fd >= 0) close(errors_fd);
  const bool written = write(fd, script.data(), script.size()) == static_cast<ssize_t>(script.size());
  close(fd);
  std::string image;
  int status = -1;
  if (written) {
    const std::string errors = errors_fd >= 0 ? ShellQuoted(errors_path) : "/dev/null";
    FILE* pipe = popen(("gnuplot " + ShellQuoted(script_path) + " 2>" + errors).c_str(), "r");
    if (pipe != nullptr) {
      char buffer[1 << 16];
      std::size_t got;
      while ((got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) image.append(buffer, got);
      status = pclose(pipe);
    }
  }
  unlink(script_path.c_str());
  // gnuplot's diagnosis: its last non-empty stderr line, for the one-line message.
  std::string diagnosis;
  if (errors_fd >= 0) {
    std::ifstream errors_file(errors_path);
    for (std::string line; std::getline(errors_file, line);) {
      if (line.find_first_not_of(" \t\r^") != std::string::npos) diagnosis = line;
    }
    unlink(errors_path.c_str());
  }
  CFID_THROW_UNLESS(written, "--plot: cannot write the gnuplot script");
  CFID_THROW_UNLESS(!(WIFEXITED(status) && WEXITSTATUS(status) == 127),
                    "--plot: gnuplot is not installed (Debian: apt-get install gnuplot-nox)");
  CFID_THROW_UNLESS(WIFEXITED(status) && WEXITSTATUS(status) == 0 && !image.empty(),
                    "--plot: gnuplot failed to draw the " + what +
                        (diagnosis.empty() ? std::string() : " (gnuplot: " + diagnosis + ")"));
  internal::WriteFileAtomically(path, image, "plot");
}

std::string Terminal(const std::string& path) { return EndsWith(path, ".svg") ? "svg" : "pngcairo"; }

}  // namespace

void CheckPlotPath(const std::string& path) {
  CFID_THROW_UNLESS(EndsWith(path, ".svg") || EndsWith(path, ".png"),
                    path + ": --plot: the file name must end in .svg or .png");
}

std::string ReliabilityPlotPath(const std::string& path) {
  CheckPlotPath(path);
  return path.substr(0, path.size() - 4) + "-reliability" + path.substr(path.size() - 4);
}

void PlotConfusionMatrix(const Evaluation& evaluation, const std::string& title,
                         const std::string& path) {
  CheckPlotPath(path);
  RunGnuplot(ConfusionScript(evaluation, title, Terminal(path)), path, "confusion matrix");
}

void PlotReliabilityDiagram(const Evaluation& evaluation, const std::string& title,
                            const std::string& path) {
  CheckPlotPath(path);
  RunGnuplot(ReliabilityScript(evaluation, title, Terminal(path)), path, "reliability diagram");
}

}  // namespace cfid::app
