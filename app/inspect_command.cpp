// cfid inspect LIBRARY [--json]

#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfid/library.hpp"
#include "commands.hpp"

namespace cfid::app {
namespace {

struct InspectArgs {
  std::string library;
  bool json = false;
};

template <typename Rows>
nlohmann::ordered_json RowsJson(const Rows& rows) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index j = 0; j < rows.cols(); ++j) row.push_back(rows(i, j));
    out.push_back(std::move(row));
  }
  return out;
}

nlohmann::ordered_json ContactJson(const Contact& c) {
  nlohmann::ordered_json out = {{"type", to_string(c.type)},
                        {"point", {c.point.x(), c.point.y(), c.point.z()}},
                        {"normal", {c.normal.x(), c.normal.y(), c.normal.z()}},
                        {"mu", c.mu},
                        {"pyramid_sides", c.pyramid_sides}};
  if (c.tangent) out["tangent"] = {c.tangent->x(), c.tangent->y(), c.tangent->z()};
  return out;
}

// The names of the formations with the given indices.
std::vector<std::string> Names(const Library& library, const std::vector<std::uint32_t>& indices) {
  std::vector<std::string> names;
  for (std::uint32_t j : indices) names.push_back(library.formations()[j].formation.name());
  return names;
}

void PrintJson(const Library& library) {
  nlohmann::ordered_json hypotheses = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < library.size(); ++i) {
    const CompiledFormation& f = library.formations()[i];
    nlohmann::ordered_json contacts = nlohmann::ordered_json::array();
    for (const Contact& c : f.formation.contacts()) contacts.push_back(ContactJson(c));
    hypotheses.push_back({{"name", f.formation.name()},
                          {"dimension", f.face.dimension()},
                          {"arithmetic", to_string(f.arithmetic)},
                          {"contacts", std::move(contacts)},
                          {"generators", RowsJson(f.span.generators.transpose())},
                          {"inequalities", RowsJson(f.face.inequalities())},
                          {"equalities", RowsJson(f.face.equalities())},
                          {"inside", Names(library, library.nesting().containers(i))},
                          {"contains", Names(library, library.nesting().nested(i))},
                          {"neighbours", Names(library, library.neighbours().neighbours(i))}});
  }
  nlohmann::ordered_json out = {{"meaning", "A w <= 0 and E w = 0 for every contact wrench w in the cone; "
                                            "inside: the formations whose cones contain this one's, "
                                            "contains: those whose cones this one contains, "
                                            "neighbours: the formations a contact state changes to (the tracker's graph)"},
                        {"hypotheses", std::move(hypotheses)}};
  std::cout << out.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
}

template <typename Rows>
void PrintRows(const char* title, const Rows& rows) {
  std::cout << "  " << title << " (" << rows.rows() << "):\n";
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    std::cout << "    ";
    for (Eigen::Index j = 0; j < rows.cols(); ++j) std::cout << std::setw(12) << rows(i, j);
    std::cout << "\n";
  }
}

void PrintNames(const char* title, const std::vector<std::string>& names) {
  std::cout << "  " << title << " (" << names.size() << ")" << (names.empty() ? "" : ":") << "\n";
  for (const std::string& name : names) std::cout << "    " << name << "\n";
}

void PrintText(const Library& library) {
  std::cout << std::setprecision(5);
  std::cout << library.size() << " hypotheses; face form A w <= 0, E w = 0 for contact wrenches w"
            << " = [fx fy fz mx my mz]\n";
  for (std::size_t i = 0; i < library.size(); ++i) {
    const CompiledFormation& f = library.formations()[i];
    std::cout << "\n" << f.formation.name() << ": " << f.formation.contacts().size()
              << " contacts, dimension " << f.face.dimension() << ", "
              << f.span.generators.cols() << " generators, " << f.face.inequalities().rows()
              << " inequalities, " << f.face.equalities().rows() << " equalities ("
              << to_string(f.arithmetic) << ")\n";
    PrintRows("generators h = [d ; r x d]", f.span.generators.transpose());
    PrintRows("inequalities A", f.face.inequalities());
    PrintRows("equalities E", f.face.equalities());
    PrintNames("inside (cones that contain this one)", Names(library, library.nesting().containers(i)));
    PrintNames("contains (cones inside this one)", Names(library, library.nesting().nested(i)));
    PrintNames("neighbours (formations it changes to)", Names(library, library.neighbours().neighbours(i)));
  }
}

}  // namespace

void AddInspectCommand(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand("inspect", "Print the hypotheses of a compiled library");
  cmd->add_option("library", args->library, "Compiled library file")->required();
  cmd->add_flag("--json", args->json, "Print JSON (rows of unit norm) instead of text");
  cmd->callback([args] {
    const Library library = Library::Load(args->library);
    args->json ? PrintJson(library) : PrintText(library);
  });
}

}  // namespace cfid::app
