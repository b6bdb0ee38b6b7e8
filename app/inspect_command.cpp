// cfid inspect LIBRARY [--json | --format text|summary|json|cdd] [--hypothesis NAME] [-o PREFIX]

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfid/common/error.hpp"
#include "cfid/offline/cdd_format.hpp"
#include "cfid/offline/library.hpp"
#include "commands.hpp"
#include "common/file_io.hpp"
#include "records.hpp"
#include "text_columns.hpp"

namespace cfid::app {
namespace {

struct InspectArgs {
  std::string library;
  bool json = false;
  std::string format = "text";
  std::string hypothesis;
  std::string output;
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

void PrintJson(const Library& library, const std::vector<std::size_t>& shown) {
  nlohmann::ordered_json hypotheses = nlohmann::ordered_json::array();
  for (std::size_t i : shown) {
    const CompiledFormation& f = library.formations()[i];
    nlohmann::ordered_json contacts = nlohmann::ordered_json::array();
    for (const Contact& c : f.formation.contacts()) contacts.push_back(ContactJson(c));
    hypotheses.push_back({{"name", f.formation.name()},
                          {"label", LabelJson(f.formation.label())},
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

void PrintText(const Library& library, const std::vector<std::size_t>& shown) {
  std::cout << std::setprecision(5);
  std::cout << library.size() << " hypotheses; face form A w <= 0, E w = 0 for contact wrenches w"
            << " = [fx fy fz mx my mz]\n";
  for (std::size_t i : shown) {
    const CompiledFormation& f = library.formations()[i];
    std::cout << "\n" << f.formation.name() << (f.formation.label().empty() ? "" : " [" + f.formation.label() + "]")
              << ": " << f.formation.contacts().size()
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

// A line per formation: its sizes in aligned columns, its label (when some formation shown has
// one; padded to the longest) and its name (last: generated names run to 200 characters).
void PrintSummary(const Library& library, const std::vector<std::size_t>& shown) {
  std::size_t label_width = 0;
  for (std::size_t i : shown) {
    label_width = std::max(label_width, CharacterCount(library.formations()[i].formation.label()));
  }
  if (label_width > 0) label_width = std::max<std::size_t>(label_width, 5);
  std::cout << library.size() << " hypotheses; face form A w <= 0, E w = 0\n"
            << "contacts  dimension  generators  inequalities  equalities  arithmetic  ";
  if (label_width > 0) std::cout << PadRight("label", label_width) << "  ";
  std::cout << "name\n";
  for (std::size_t i : shown) {
    const CompiledFormation& f = library.formations()[i];
    std::cout << std::setw(8) << f.formation.contacts().size() << "  " << std::setw(9) << f.face.dimension() << "  "
              << std::setw(10) << f.span.generators.cols() << "  " << std::setw(12) << f.face.inequalities().rows()
              << "  " << std::setw(10) << f.face.equalities().rows() << "  " << PadRight(to_string(f.arithmetic), 10)
              << "  ";
    if (label_width > 0) std::cout << PadRight(f.formation.label(), label_width) << "  ";
    std::cout << f.formation.name() << "\n";
  }
}

// The hypotheses to show: every one, or the one named `name`.
std::vector<std::size_t> Shown(const Library& library, const InspectArgs& args) {
  std::vector<std::size_t> shown;
  for (std::size_t i = 0; i < library.size(); ++i) {
    if (args.hypothesis.empty() || library.formations()[i].formation.name() == args.hypothesis) shown.push_back(i);
  }
  std::string quoted;  // one line whatever was typed
  for (char c : args.hypothesis) quoted += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? '?' : c;
  CFID_THROW_UNLESS(!shown.empty(), args.library + ": --hypothesis: no hypothesis named '" + quoted + "'");
  return shown;
}

// cddlib's formats: PREFIX.ine (the face form) and PREFIX.ext (the generators), both or neither.
void WriteCdd(const ContactFormation& f, const std::string& prefix) {
  internal::WriteFilesAtomically({{prefix + ".ine", CddInequalities(f), "H-representation"},
                                  {prefix + ".ext", CddGenerators(f), "V-representation"}});
}

}  // namespace

void AddInspectCommand(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand("inspect", "Print the hypotheses of a compiled library");
  cmd->add_option("library", args->library, "Compiled library file")->required();
  CLI::Option* json = cmd->add_flag("--json", args->json, "Print JSON (rows of unit norm): --format json");
  cmd->add_option("--format", args->format,
                  "text (default: every row), summary (a line per hypothesis), json, or cdd: one "
                  "hypothesis's exact face form (computed again, also for a floating library) and "
                  "generators in cddlib's formats, to PREFIX.ine and PREFIX.ext (needs --hypothesis and -o)")
      ->check(CLI::IsMember({"text", "summary", "json", "cdd"}))
      ->excludes(json);
  cmd->add_option("--hypothesis", args->hypothesis, "Show only the hypothesis of this name");
  cmd->add_option("-o,--output", args->output, "With --format cdd: the files' path without .ine and .ext");
  cmd->callback([args] {
    if (args->json) args->format = "json";
    if (args->format == "cdd") {
      CFID_THROW_UNLESS(!args->hypothesis.empty(), "--format cdd: needs --hypothesis NAME (one cone per file)");
      CFID_THROW_UNLESS(!args->output.empty(), "--format cdd: needs -o PREFIX (writes PREFIX.ine and PREFIX.ext)");
    } else {
      CFID_THROW_UNLESS(args->output.empty(), "-o: only with --format cdd (the other formats go to standard output)");
    }
    const Library library = Library::Load(args->library);
    const std::vector<std::size_t> shown = Shown(library, *args);
    if (args->format == "cdd") {
      WriteCdd(library.formations()[shown.front()].formation, args->output);
    } else if (args->format == "json") {
      PrintJson(library, shown);
    } else if (args->format == "summary") {
      PrintSummary(library, shown);
    } else {
      PrintText(library, shown);
    }
  });
}

}  // namespace cfid::app
