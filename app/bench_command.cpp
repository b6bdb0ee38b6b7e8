// cfid bench [--json] [--quick]: the face-form kernel against cddlib's and GLPK's LP on this
// machine (docs/benchmarks.md).

#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "machine_bench.hpp"

namespace cfid::app {
namespace {

struct BenchArgs {
  bool json = false;
  bool quick = false;
};

nlohmann::ordered_json ToJson(const bench::MachineBench& b) {
  nlohmann::ordered_json cones = nlohmann::ordered_json::array();
  for (const bench::ConeBench& c : b.cones) {
    cones.push_back({{"name", c.name},
                     {"contacts", c.contacts},
                     {"pyramid_sides", c.pyramid_sides},
                     {"generators", c.generators},
                     {"dimension", c.dimension},
                     {"rows", c.rows},
                     {"kernel_ns_per_sample", c.kernel_ns},
                     {"plain_loop_ns_per_sample", c.plain_ns},
                     {"cddlib_lp_us_per_sample", c.cddlib_lp_us},
                     {"glpk_lp_us_per_sample", c.glpk_lp_us},
                     {"cddlib_lp_over_kernel", c.cddlib_lp_us * 1e3 / c.kernel_ns},
                     {"glpk_lp_over_kernel", c.glpk_lp_us * 1e3 / c.kernel_ns},
                     {"kernel_gflops", c.kernel_gflops},
                     {"kernel_share_of_fma_peak", c.kernel_gflops / b.fma_gflops},
                     {"fma_limit_ns_per_sample", 12.0 * c.rows / b.fma_gflops},
                     {"answers_agree", c.answers_agree}});
  }
  return {{"format", "cfid-bench/1"},
          {"quick", b.quick},
          {"repetitions", b.repetitions},
          {"fma_gflops", b.fma_gflops},
          {"fused_multiply_add", b.fused},
          {"seconds", b.seconds},
          {"cones", std::move(cones)}};
}

void PrintText(const bench::MachineBench& b) {
  std::printf("measured %s throughput, one core: %.1f GFLOP/s (double precision)\n\n",
              b.fused ? "FMA" : "multiply-add (this build has no FMA instructions)", b.fma_gflops);
  std::printf("%-18s %4s %5s %10s %10s %10s %10s %9s %9s %8s %8s %6s\n", "cone", "rows", "dim",
              "kernel ns", "plain ns", "cddlib us", "GLPK us", "cdd/kern", "GLPK/kern", "GFLOP/s",
              "of peak", "agree");
  for (const bench::ConeBench& c : b.cones) {
    std::printf("%-18s %4d %5d %10.1f %10.1f %10.1f %10.1f %9.0f %9.0f %8.1f %7.0f%% %6s\n",
                c.name.c_str(), c.rows, c.dimension, c.kernel_ns, c.plain_ns, c.cddlib_lp_us,
                c.glpk_lp_us, c.cddlib_lp_us * 1e3 / c.kernel_ns, c.glpk_lp_us * 1e3 / c.kernel_ns,
                c.kernel_gflops, 100 * c.kernel_gflops / b.fma_gflops, c.answers_agree ? "yes" : "NO");
  }
  std::printf("\nper sample, medians of %d repetitions; readings inside each cone, so every row is "
              "applied (%.1f s)\n", b.repetitions, b.seconds);
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Time the face-form test against cddlib's and GLPK's LP on this machine");
  cmd->add_flag("--json", args->json, "Print JSON (docs/benchmarks.md)");
  cmd->add_flag("--quick", args->quick, "A few seconds: fewer cones, shorter timings");
  cmd->callback([args] {
    const bench::MachineBench result = bench::RunMachineBench(args->quick, [&](const std::string& name) {
      if (!args->json) {
        std::fprintf(stderr, "cfid: timing %s\n", name.c_str());
      }
    });
    if (args->json) {
      std::cout << ToJson(result).dump(2) << "\n";
    } else {
      PrintText(result);
    }
    std::fflush(stdout);
  });
}

}  // namespace cfid::app
