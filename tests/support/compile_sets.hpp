#pragma once
// Hypothesis files for the tests of compiles on several processes (compile_cli_test,
// mpi_cli_test): the bundled paper example, and small sets cut from the formations `cfid
// hypothesize` generates for the bundled peg-in-hole scene.

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfid/model/contact.hpp"
#include "support/floating_failures.hpp"
#include "support/run_cfid.hpp"
#include "support/test_files.hpp"

namespace cfid::testing {

inline const std::string kPaperHypotheses = std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json";

// The hypotheses file of the generated peg formations that `keep(index, hypothesis)` keeps,
// written as `name` in the test's folder; returns its path.
template <typename Keep>
std::string GeneratedSubset(const std::string& name, Keep keep) {
  const std::string all = TestPath("peg-all.json");
  RunOk({"hypothesize", std::string(CFID_SOURCE_DIR) + "/examples/scenes/peg-in-hole.json", "-o", all});
  nlohmann::json document = nlohmann::json::parse(ReadTestFile(all));
  nlohmann::json kept = nlohmann::json::array();
  for (std::size_t i = 0; i < document["hypotheses"].size(); ++i) {
    if (keep(i, document["hypotheses"][i])) kept.push_back(document["hypotheses"][i]);
  }
  document["hypotheses"] = kept;
  return WriteTestFile(name, document.dump());
}

// A generated set that compiles in about a second and nests: the formations of at most four
// contacts at the second orientation (two corners on the floor lie in those two on the floor and
// two on a wall).
inline std::string SmallGeneratedSet() {
  return GeneratedSubset("generated.json", [](std::size_t, const nlohmann::json& h) {
    const std::string name = h["name"];
    return h["contacts"].size() <= 4 && name.compare(name.size() - 3, 3, "@o1") == 0;
  });
}

// FloatingFailureFormations as a hypotheses file in the test's folder; returns its path.
inline std::string FloatingFailureSet() {
  nlohmann::json hypotheses = nlohmann::json::array();
  for (const ContactFormation& formation : FloatingFailureFormations()) {
    nlohmann::json contacts = nlohmann::json::array();
    for (const Contact& c : formation.contacts()) {
      contacts.push_back({{"type", "B"},
                          {"point", {c.point.x(), c.point.y(), c.point.z()}},
                          {"normal", {c.normal.x(), c.normal.y(), c.normal.z()}},
                          {"mu", c.mu},
                          {"pyramid_sides", c.pyramid_sides}});
    }
    hypotheses.push_back({{"name", formation.name()}, {"contacts", contacts}});
  }
  return WriteTestFile("failing.json", nlohmann::json{{"format", "cfid-hypotheses/1"}, {"hypotheses", hypotheses}}.dump());
}

}  // namespace cfid::testing
