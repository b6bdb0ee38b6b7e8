// cfid simulate HYPOTHESES.json --sensor SENSOR.json --trials N --seed S -o DIR
//               [--min-normal-force F] [--max-normal-force F] [--max-friction-use U]
//               [--load-sharing SPEC] [--formation NAME]... [--trajectory [--dwell D]]

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cfid/common/error.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/offline/neighbours.hpp"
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
  bool trajectory = false;
  double mean_dwell = kDefaultMeanDwell;
};

// The number of times the formation changes from one reading to the next.
std::size_t Changes(const std::vector<SimulatedReading>& readings) {
  std::size_t changes = 0;
  for (std::size_t k = 1; k < readings.size(); ++k) changes += readings[k].formation != readings[k - 1].formation;
  return changes;
}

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
  const std::vector<SimulatedReading> readings =
      args.trajectory ? SimulateTrajectory(formations, ComputeNeighbours(formations), sensor,
                                           TrajectoryOptions{args.options, args.mean_dwell})
                      : Simulate(formations, sensor, args.options);
  SaveSimulation(args.output, formations, readings);
  std::cout << "cfid: wrote " << readings.size() << " readings of " << formations.size()
            << " formations";
  if (args.trajectory) std::cout << " (a trajectory with " << Changes(readings) << " changes)";
  std::cout << " to " << args.output << "/readings.csv and " << args.output << "/truth.csv\n";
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
  CLI::Option* trajectory = cmd->add_flag(
      "--trajectory", args->trajectory,
      "Draw one sequence: the formation changes to a neighbour after each dwell, the load drifts "
      "within one (docs/evaluation.md)");
  cmd->add_option("--dwell", args->mean_dwell,
                  "Mean number of readings a formation lasts in a trajectory (uniform in [D/2, 3D/2])")
      ->default_val(args->mean_dwell)
      ->needs(trajectory);
  cmd->callback([args] { RunSimulate(*args); });
}

}  // namespace cfid::app
