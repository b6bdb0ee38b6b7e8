#include <cstddef>
#include <cstdlib>
#include <string>
#include <type_traits>

#include "cfid/common/error.hpp"
#include "commands.hpp"

namespace cfid::app {
namespace {

// A validator that refuses what CheckTrackOptions refuses, with its message, once CLI11 has
// parsed the number: an option's own range, whatever the others' values.
template <typename T>
CLI::Validator TrackCheck(T TrackOptions::*field) {
  return CLI::Validator(
      [field](std::string& text) -> std::string {
        TrackOptions options;
        char* end = nullptr;
        // strtod, not stod: a subnormal value is a number too.
        const double value = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0') return "not a number: " + text;
        if constexpr (std::is_integral_v<T>) {
          // A count is decimal digits without a leading zero (CLI11 would read 010 as octal),
          // at most nine of them (a larger one's conversion could be undefined); any other
          // text is refused with the option's own message, as -1, which every count refuses.
          const std::size_t digits = text[0] == '-' || text[0] == '+' ? 1 : 0;
          const bool whole = text == "0" || (text.size() > digits && text.size() <= digits + 9 && text[digits] != '0' &&
                                             text.find_first_not_of("0123456789", digits) == std::string::npos);
          options.*field = whole ? static_cast<T>(value) : -1;
        } else {
          options.*field = static_cast<T>(value);
        }
        try {
          CheckTrackOptions(options);
        } catch (const Error& e) {
          // The value as typed: CheckTrackOptions prints a number as a double, 1.23457e+06.
          const std::string message = e.what();
          return message.substr(0, message.rfind(" (got ")) + " (got " + text + ")";
        }
        return "";
      },
      "");
}

}  // namespace

std::vector<CLI::Option*> AddTrackOptions(CLI::App& cmd, TrackOptions& options) {
  return {
      cmd.add_option("--switch-rate", options.switch_rate,
                     "With --track: probability that the formation changes between two readings, in (0, 1)")
          ->default_val(options.switch_rate)
          ->check(TrackCheck(&TrackOptions::switch_rate)),
      cmd.add_option("--jump-share", options.jump_share,
                     "With --track: share of a change that goes to formations that are not neighbours, in (0, 1]")
          ->default_val(options.jump_share)
          ->check(TrackCheck(&TrackOptions::jump_share)),
      cmd.add_option("--outlier-probability", options.outlier_probability,
                     "With --track: probability that a reading is an outlier no formation explains, in [0, 1)")
          ->default_val(options.outlier_probability)
          ->check(TrackCheck(&TrackOptions::outlier_probability)),
      cmd.add_option("--lag", options.lag,
                     "With --track: answer each reading after the next L (a fixed-lag smoother); 0 filters")
          ->option_text("L")
          ->default_val(options.lag)
          ->check(TrackCheck(&TrackOptions::lag)),
      cmd.add_option("--window", options.window,
                     "With --track: emit the likelihood of the mean of the last W readings, tempered by 1/W "
                     "(the load taken as persistent over W readings); 1 emits each reading's own")
          ->option_text("W")
          ->default_val(options.window)
          ->check(TrackCheck(&TrackOptions::window)),
  };
}

}  // namespace cfid::app
