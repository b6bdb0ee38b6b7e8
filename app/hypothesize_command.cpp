// cfid hypothesize SCENE.json -o HYPOTHESES.json [--resolution N] [--translation-samples M]
//                  [--tolerance T] [--max-hypotheses N]

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "cfid/common/error.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "commands.hpp"

namespace cfid::app {
namespace {

struct HypothesizeArgs {
  std::string scene;
  std::string output;
  std::optional<int> rotation_levels;
  std::optional<int> translation_samples;
  std::optional<double> tolerance;
  std::size_t max_hypotheses = kDefaultMaxHypotheses;
};

void RunHypothesize(const HypothesizeArgs& args) {
  Scene scene = LoadScene(args.scene);
  if (args.rotation_levels) scene.resolution.rotation_levels = *args.rotation_levels;
  if (args.translation_samples) scene.resolution.translation_samples = *args.translation_samples;
  if (args.tolerance) {
    if (!(*args.tolerance < LargestTolerance(scene))) {
      std::ostringstream out;
      out << "--tolerance: must be below " << kMaxToleranceFraction << " times the shortest edge of W and E, "
          << LargestTolerance(scene) << " in " << args.scene;
      throw Error(out.str());
    }
    scene.tolerance = *args.tolerance;
  }
  HypothesisSet set;
  try {
    set = Hypothesize(scene, args.max_hypotheses);
  } catch (const Error& e) {
    throw Error(args.scene + ": " + e.what());
  }
  SaveHypotheses(args.output, scene, set);
  std::cout << "cfid: " << set.orientations << (set.orientations == 1 ? " orientation, " : " orientations, ")
            << set.poses_tested
            << " poses tested (" << set.poses_in_contact << " in contact, " << set.poses_interpenetrating
            << " interpenetrating): wrote " << set.formations.size() << " hypotheses to " << args.output
            << " (" << set.duplicates << " duplicates dropped)\n";
}

}  // namespace

void AddHypothesizeCommand(CLI::App& app) {
  auto args = std::make_shared<HypothesizeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "hypothesize", "Generate contact formation hypotheses from a scene's geometry and pose uncertainty");
  cmd->add_option("scene", args->scene, "Scene (cfid-scene/1 JSON)")->required();
  cmd->add_option("-o,--output", args->output, "Hypotheses file to write (cfid-hypotheses/1 JSON)")
      ->required();
  cmd->add_option("--resolution", args->rotation_levels,
                  "Orientations per uncertain rotation axis (odd; overrides the scene's resolution.rotation)")
      ->check(CLI::Range(1, kMaxResolution))
      ->check(CLI::Validator(
          [](std::string& value) { return std::stoi(value) % 2 == 1 ? std::string() : "must be odd"; },
          "ODD"));
  cmd->add_option("--translation-samples", args->translation_samples,
                  "Samples per uncertain translation axis on each contact surface (overrides "
                  "resolution.translation)")
      ->check(CLI::Range(1, kMaxResolution));
  cmd->add_option("--tolerance", args->tolerance, "Contact distance tolerance (overrides the scene's)")
      // Not CLI::PositiveNumber: it lets "nan" through and words its refusal with DBL_MAX in full.
      ->check(CLI::Validator(
          [](std::string& value) {
            char* end = nullptr;
            const double t = std::strtod(value.c_str(), &end);
            return end != value.c_str() && *end == '\0' && std::isfinite(t) && t > 0
                       ? std::string()
                       : "must be a finite number > 0";
          },
          "POSITIVE"));
  // CLI::Range also refuses "-1", which CLI11 wraps to a huge unsigned value.
  cmd->add_option("--max-hypotheses", args->max_hypotheses,
                  "Stop with an error when the scene gives more hypotheses than this")
      ->default_val(args->max_hypotheses)
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 32));
  cmd->callback([args] { RunHypothesize(*args); });
}

}  // namespace cfid::app
