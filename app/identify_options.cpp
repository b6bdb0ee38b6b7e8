#include <cerrno>
#include <cstdlib>

#include "cfid/common/error.hpp"
#include "commands.hpp"

namespace cfid::app {

void AddIdentifyOptions(CLI::App& cmd, std::string& method, IdentifyOptions& options) {
  method = to_string(options.method);
  cmd.add_option("--method", method, "Identification method: specific or paper "
                 "(docs/identification.md)")->default_val(method);
  cmd.add_option("--significance", options.significance,
                 "Method specific: goodness of fit below which a formation does not fit")
      ->default_val(options.significance);
  cmd.add_option("--samples", options.samples,
                 "Monte Carlo samples N (eq. 40); 0: 4096 for method paper, 2048 for specific")
      ->default_val(options.samples);
  cmd.add_option("--seed", options.seed, "Monte Carlo seed")
      ->default_val(options.seed)
      ->check(SeedValidator());
  cmd.add_option("--single-contact-prior", options.single_contact_prior,
                 "Method specific: prior probability that one contact carries all of a "
                 "formation's load, in [0, 1)")
      ->default_val(options.single_contact_prior);
  cmd.add_option("--dominant-contact-prior", options.dominant_contact_prior,
                 "Method specific: prior probability that one contact carries most of a "
                 "formation's load (the others at most the library's dominant share), in [0, 1)")
      ->default_val(options.dominant_contact_prior);
  cmd.add_option("--unloaded-probability", options.unloaded_probability,
                 "Method specific: prior probability that a contact carries no load, in [0, 1)")
      ->default_val(options.unloaded_probability);
  cmd.add_option("--solid-angle-directions", options.solid_angle_directions,
                 "Method specific: directions drawn per cone for its solid angle")
      ->default_val(options.solid_angle_directions);
  cmd.add_option("--tolerance", options.tolerance,
                 "Membership tolerance in error-box units (docs/identification.md)")
      ->default_val(options.tolerance);
  cmd.add_flag_callback("--no-prune", [&options] { options.prune = false; },
                        "Compute every field of every hypothesis: no cone skipped by its distance bound, "
                        "d_noise solved for all (the same answer, slower; docs/identification.md)");
}

CLI::Validator SeedValidator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 20 &&
                            text.find_first_not_of("0123456789") == std::string::npos;
        errno = 0;
        if (digits) (void)std::strtoull(text.c_str(), nullptr, 10);
        if (!digits || errno == ERANGE) {
          return "a seed is a whole number from 0 to 18446744073709551615 (got " + text + ")";
        }
        return "";
      },
      "SEED");
}

IdentifyOptions WithMethod(IdentifyOptions options, const std::string& method) {
  try {
    options.method = ParseIdentifyMethod(method);
  } catch (const Error& e) {
    throw Error(std::string("--method: ") + e.what());
  }
  return options;
}

}  // namespace cfid::app
