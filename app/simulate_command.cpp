// cfid simulate HYPOTHESES.json --sensor SENSOR.json --trials N --seed S -o DIR
//               [--min-normal-force F] [--max-normal-force F] [--max-friction-use U]
//               [--load-sharing SPEC] [--formation NAME]...

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cfid/error.hpp"
#include "cfid/hypotheses.hpp"
#include "cfid/sensor.hpp"
#include "cfid/simulate.hpp"
#include "commands.hpp"

namespace cfid::app {
namespace {

struct SimulateArgs {
  std::string hypotheses;
  std::string sensor;
  std::string output;
  std::string load_sharing;
  std::vector<std::string> only;
  SimulationOptions options;
};

void RunSimulate(SimulateArgs args) {
  try {
    args.options.load_sharing = ParseLoadSharing(args.load_sharing);
  } catch (const Error& e) {
    throw Error(std::string("--load-sharing: ") + e.what());
  }
  const std::vector<ContactFormation> formations = LoadHypotheses(args.hypotheses);
  for (const std::string& name : args.only) {
    std::size_t i = 0;
    while (i < formations.size() && formations[i].name() != name) ++i;
    if (i == formations.size()) {
      throw Error("--formation: '" + name + "' is not a hypothesis of " + args.hypotheses);
    }
    args.options.formations.push_back(i);
  }
  for (std::size_t i = 0; i < formations.size(); ++i) {
    const std::string problem = TruthNameProblem(formations[i].name());
    if (!problem.empty()) {
      throw Error(args.hypotheses + ": hypotheses[" + std::to_string(i) + "].name: " + problem);
    }
  }
  const SensorModel sensor = LoadSensorModel(args.sensor);
  const std::vector<SimulatedReading> readings = Simulate(formations, sensor, args.options);
  SaveSimulation(args.output, formations, readings);
  std::cout << "cfid: wrote " << readings.size() << " readings of " << formations.size()
            << " formations to " << args.output << "/readings.csv and " << args.output
            << "/truth.csv\n";
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Simulate readings of known contact formations (readings.csv, truth.csv)");
  cmd->add_option("hypotheses", args->hypotheses, "Hypotheses (cfid-hypotheses/1 JSON)")->required();
  cmd->add_option("--sensor", args->sensor, "Sensor model (cfid-sensor/1 JSON): frame and noise")
      ->required();
  cmd->add_option("-o,--output", args->output, "Output folder")->required();
  SimulationOptions& o = args->options;
  cmd->add_option("--trials", o.trials, "Number of readings")->default_val(o.trials);
  cmd->add_option("--seed", o.seed, "Seed")->default_val(o.seed)->check(SeedValidator());
  cmd->add_option("--min-normal-force", o.min_normal_force, "Smallest total normal force")
      ->default_val(o.min_normal_force);
  cmd->add_option("--max-normal-force", o.max_normal_force, "Largest total normal force")
      ->default_val(o.max_normal_force);
  cmd->add_option("--max-friction-use", o.max_friction_use,
                  "Largest friction use, 0 (normal force only) to 1 (pyramid boundary)")
      ->default_val(o.max_friction_use);
  args->load_sharing = to_string(o.load_sharing);
  cmd->add_option("--load-sharing", args->load_sharing,
                  "How the normal force is shared among the contacts: a comma-separated list of "
                  "dominant and dirichlet:A, one drawn per trial (docs/evaluation.md)")
      ->default_val(args->load_sharing);
  cmd->add_option("--formation", args->only,
                  "Draw only this formation (repeat for several); default: all of them");
  cmd->callback([args] { RunSimulate(*args); });
}

}  // namespace cfid::app
