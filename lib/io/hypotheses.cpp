#include "cfid/io/hypotheses.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <optional>

#include "cfid/common/error.hpp"
#include "common/file_io.hpp"
#include "io/json_reader.hpp"
#include "io/parsers.hpp"

namespace cfid {
namespace {

using internal::JsonField;
using internal::Quoted;

struct Defaults {
  std::optional<double> mu;
  int pyramid_sides = kDefaultPyramidSides;
};

ContactType ReadType(const JsonField& field) {
  const std::string type = field.String();
  if (type == "A") return ContactType::kA;
  if (type == "B") return ContactType::kB;
  if (type == "C") return ContactType::kC;
  field.Fail("must be \"A\", \"B\" or \"C\" (got " + Quoted(type) + ")");
}

// A hypothesis's pose is where the hypothesis phase found it (docs/file-formats.md), checked
// whole so that a malformed one is not carried along; its orientation offset places the
// formation on the pose grid for the neighbour graph, and the rest is a record for the reader.
Vector3 ReadOrientationOffset(const JsonField& pose) {
  pose.RequireObject({"orientation", "rotation_offset", "rotation", "translation"});
  if (pose["orientation"].Integer() < 0) pose["orientation"].Fail("must be >= 0");
  (void)pose["rotation"].Matrix3Value();
  (void)pose["translation"].Vector3Value();
  return pose["rotation_offset"].Vector3Value();
}

Contact ReadContact(const JsonField& field, const Defaults& defaults) {
  field.RequireObject({"type", "point", "normal", "mu", "pyramid_sides", "tangent"});
  Contact contact;
  contact.type = ReadType(field["type"]);
  contact.point = field["point"].Vector3Value();
  contact.normal = field["normal"].Vector3Value();
  if (const auto mu = field.Optional("mu")) {
    contact.mu = internal::ReadFriction(*mu);
  } else if (defaults.mu.has_value()) {
    contact.mu = *defaults.mu;
  } else {
    field.FailAt("mu", "missing (and the file has no defaults.mu)");
  }
  const auto sides = field.Optional("pyramid_sides");
  contact.pyramid_sides = sides ? internal::ReadPyramidSides(*sides) : defaults.pyramid_sides;
  if (const auto tangent = field.Optional("tangent")) contact.tangent = tangent->Vector3Value();

  const std::string problem = ContactProblem(contact);
  if (!problem.empty()) field.FailAtNamedField(problem);
  return contact;
}

}  // namespace

}  // namespace cfid

namespace cfid::internal {

std::vector<ContactFormation> ParseHypotheses(const std::string& text, const std::string& source) {
  const nlohmann::json json = JsonField::Parse(text, source);
  const JsonField root(json, source);
  root.RequireObject({"format", "defaults", "hypotheses"});
  const std::string format = root["format"].String();
  if (format != kHypothesesFormat) {
    root["format"].Fail("must be \"" + std::string(kHypothesesFormat) + "\" (got " +
                        Quoted(format) + ")");
  }

  Defaults defaults;
  if (const auto d = root.Optional("defaults")) {
    d->RequireObject({"mu", "pyramid_sides"});
    if (const auto mu = d->Optional("mu")) defaults.mu = internal::ReadFriction(*mu);
    if (const auto sides = d->Optional("pyramid_sides")) defaults.pyramid_sides = internal::ReadPyramidSides(*sides);
  }

  const JsonField list = root["hypotheses"];
  const std::size_t count = list.RequireArray(/*non_empty=*/true);
  std::vector<ContactFormation> formations;
  formations.reserve(count);
  std::map<std::string, std::size_t> first_index;
  for (std::size_t i = 0; i < count; ++i) {
    const JsonField item = list[i];
    item.RequireObject({"name", "label", "pose", "contacts"});
    std::optional<Vector3> orientation_offset;
    if (const auto pose = item.Optional("pose")) orientation_offset = ReadOrientationOffset(*pose);
    const std::string name = item["name"].String();
    // Names appear in messages and in the one-line-per-hypothesis text output.
    if (const std::string problem = NameProblem(name); !problem.empty()) {
      item["name"].Fail(problem + (name.empty() ? "" : " (got " + Quoted(name) + ")"));
    }
    const auto [it, inserted] = first_index.emplace(name, i);
    if (!inserted) {
      item["name"].Fail("duplicate name " + Quoted(name) + " (also hypotheses[" +
                        std::to_string(it->second) + "])");
    }
    const JsonField contacts = item["contacts"];
    const std::size_t n = contacts.RequireArray(/*non_empty=*/true);
    std::vector<Contact> parsed;
    parsed.reserve(n);
    for (std::size_t j = 0; j < n; ++j) parsed.push_back(ReadContact(contacts[j], defaults));
    std::string label;
    if (const auto field = item.Optional("label")) {
      label = field->String();
      const std::string problem = LabelProblem(label);
      if (!problem.empty()) field->Fail(problem);
    }
    formations.emplace_back(name, std::move(parsed), orientation_offset, std::move(label));
  }
  return formations;
}

}  // namespace cfid::internal

namespace cfid {

std::vector<ContactFormation> LoadHypotheses(const std::string& path) {
  return internal::ParseHypotheses(internal::ReadWholeFile(path, ""), path);
}

}  // namespace cfid
