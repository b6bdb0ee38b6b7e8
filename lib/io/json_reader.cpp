#include "io/json_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include "cfid/common/error.hpp"
#include "cfid/model/contact.hpp"

namespace cfid::internal {
namespace {

const char* TypeName(const nlohmann::json& v) {
  if (v.is_number()) return "a number";
  return v.type_name();  // "object", "array", "string", "boolean", "null"
}

// nlohmann's messages start with "[json.exception.parse_error.101] "; the tag helps nobody.
std::string WithoutExceptionTag(const std::string& message) {
  const std::size_t end = message.find("] ");
  return message.rfind("[json.exception", 0) == 0 && end != std::string::npos
             ? message.substr(end + 2)
             : message;
}

// Builds the document like nlohmann's own parser, without recursion (so any nesting depth is
// safe), and keeps the path of the value being read, so that a number too large for a double
// and a key given twice are reported at their field instead of passing as a bare parse error or
// (nlohmann's default for a repeated key) silently keeping the last value.
class DomBuilder : public nlohmann::json::json_sax_t {
 public:
  DomBuilder(nlohmann::json& root, const std::string& source) : root_(root), source_(source) {}

  bool null() override { return Add(nullptr); }
  bool boolean(bool v) override { return Add(v); }
  bool number_integer(number_integer_t v) override { return Add(v); }
  bool number_unsigned(number_unsigned_t v) override { return Add(v); }
  bool number_float(number_float_t v, const string_t&) override { return Add(v); }
  bool string(string_t& v) override { return Add(std::move(v)); }
  bool binary(binary_t& v) override { return Add(nlohmann::json::binary(std::move(v))); }
  bool start_object(std::size_t) override { return Open(nlohmann::json::object()); }
  bool start_array(std::size_t) override { return Open(nlohmann::json::array()); }
  bool end_object() override { return Close(); }
  bool end_array() override { return Close(); }
  bool key(string_t& key) override {
    Level& top = open_.back();
    if (top.container->contains(key)) {
      const std::string path = ContainerPath();
      throw Error(source_ + ": " + (path.empty() ? "" : path + ".") + PathKey(key) +
                  ": duplicate field (a field may appear only once in an object)");
    }
    top.key = std::move(key);
    return true;
  }
  bool parse_error(std::size_t, const std::string& last_token,
                   const nlohmann::json::exception& e) override {
    if (dynamic_cast<const nlohmann::json::out_of_range*>(&e) != nullptr) {  // "1e999"
      throw Error(source_ + ": " + ValuePath() + ": must be finite (" + last_token.substr(0, 40) +
                  " overflows a double)");
    }
    throw Error(source_ + ": invalid JSON: " + WithoutExceptionTag(e.what()));
  }

 private:
  struct Level {
    nlohmann::json* container;
    std::string key;  // the current member of an object
  };

  // The path of the innermost open container ("" for the top level).
  std::string ContainerPath() const {
    std::string path;
    for (std::size_t i = 0; i + 1 < open_.size(); ++i) {  // each one's current element is in it
      path = Member(path, open_[i], open_[i].container->size() - 1);
    }
    return path;
  }
  // The path of the value being read, which is not yet in its container ("top level" if none).
  std::string ValuePath() const {
    if (open_.empty()) return "top level";
    return Member(ContainerPath(), open_.back(), open_.back().container->size());
  }
  static std::string Member(const std::string& path, const Level& level, std::size_t index) {
    if (level.container->is_array()) return path + "[" + std::to_string(index) + "]";
    return (path.empty() ? "" : path + ".") + PathKey(level.key);
  }

  static std::string PathKey(const std::string& key) {
    const bool plain = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    return plain ? key : Quoted(key);
  }

  bool Add(nlohmann::json value) {
    Insert(std::move(value));
    return true;
  }
  // Puts `value` where the parser is and returns where it now lives.
  nlohmann::json* Insert(nlohmann::json value) {
    if (open_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    Level& top = open_.back();
    if (top.container->is_array()) {
      top.container->push_back(std::move(value));
      return &top.container->back();
    }
    return &((*top.container)[top.key] = std::move(value));
  }
  bool Open(nlohmann::json container) {
    open_.push_back(Level{Insert(std::move(container)), std::string()});
    return true;
  }
  bool Close() {
    open_.pop_back();
    return true;
  }

  nlohmann::json& root_;
  const std::string& source_;
  // The open containers, outermost first. Each is the newest element of the one before, which
  // grows only after it closes, so the pointers stay valid.
  std::vector<Level> open_;
};

}  // namespace

nlohmann::json JsonField::Parse(const std::string& text, const std::string& source) {
  nlohmann::json json;
  DomBuilder builder(json, source);
  nlohmann::json::sax_parse(text, &builder);
  return json;
}

std::string Quoted(const std::string& text) {
  return nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

JsonField::JsonField(const nlohmann::json& value, std::string source, std::string path)
    : value_(value), source_(std::move(source)), path_(std::move(path)) {}

void JsonField::Fail(const std::string& problem) const {
  throw Error(source_ + ": " + (path_.empty() ? std::string("top level") : path_) + ": " + problem);
}

void JsonField::FailAt(const std::string& key, const std::string& problem) const {
  throw Error(source_ + ": " + (path_.empty() ? key : path_ + "." + key) + ": " + problem);
}

void JsonField::FailAtNamedField(const std::string& field_problem) const {
  const std::size_t colon = field_problem.find(": ");
  if (colon == std::string::npos) Fail(field_problem);
  FailAt(field_problem.substr(0, colon), field_problem.substr(colon + 2));
}

void JsonField::RequireObject(std::initializer_list<const char*> allowed) const {
  if (!value_.is_object()) Fail(std::string("must be an object, not ") + TypeName(value_));
  for (const auto& item : value_.items()) {
    const bool known = std::any_of(allowed.begin(), allowed.end(),
                                   [&](const char* key) { return item.key() == key; });
    if (!known) {
      std::string keys;
      for (const char* key : allowed) keys += std::string(keys.empty() ? "" : ", ") + key;
      Fail("unknown field " + Quoted(item.key()) + " (expected one of: " + keys + ")");
    }
  }
}

bool JsonField::Has(const char* key) const { return value_.contains(key); }

JsonField JsonField::operator[](const char* key) const {
  if (!value_.contains(key)) FailAt(key, "missing");
  return JsonField(value_.at(key), source_, path_.empty() ? key : path_ + "." + key);
}

std::optional<JsonField> JsonField::Optional(const char* key) const {
  if (!value_.contains(key)) return std::nullopt;
  return (*this)[key];
}

std::size_t JsonField::RequireArray(bool non_empty) const {
  if (!value_.is_array()) Fail(std::string("must be an array, not ") + TypeName(value_));
  if (non_empty && value_.empty()) Fail("must not be empty");
  return value_.size();
}

JsonField JsonField::operator[](std::size_t i) const {
  return JsonField(value_.at(i), source_, path_ + "[" + std::to_string(i) + "]");
}

std::string JsonField::String() const {
  if (!value_.is_string()) Fail(std::string("must be a string, not ") + TypeName(value_));
  return value_.get<std::string>();
}

double JsonField::Number() const {
  if (!value_.is_number()) Fail(std::string("must be a number, not ") + TypeName(value_));
  const double v = value_.get<double>();
  if (!std::isfinite(v)) Fail("must be finite");
  return v;
}

long long JsonField::Integer() const {
  if (value_.is_number_unsigned() && value_.get<unsigned long long>() > (1ULL << 62)) {
    Fail("integer out of range");
  }
  if (value_.is_number_float()) Fail("must be an integer (got " + value_.dump() + ")");
  if (!value_.is_number_integer()) Fail(std::string("must be an integer, not ") + TypeName(value_));
  return value_.get<long long>();
}

template <int Rows>
Eigen::Matrix<double, Rows, 1> JsonField::FixedVector() const {
  if (!value_.is_array() || value_.size() != Rows) {
    Fail("must be an array of " + std::to_string(Rows) + " numbers");
  }
  Eigen::Matrix<double, Rows, 1> v;
  for (int i = 0; i < Rows; ++i) v[i] = (*this)[static_cast<std::size_t>(i)].Number();
  return v;
}

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> JsonField::FixedMatrix() const {
  if (!value_.is_array() || value_.size() != Rows) {
    Fail("must be an array of " + std::to_string(Rows) + " rows of " + std::to_string(Cols) +
         " numbers");
  }
  Eigen::Matrix<double, Rows, Cols> m;
  for (int i = 0; i < Rows; ++i) {
    m.row(i) = (*this)[static_cast<std::size_t>(i)].FixedVector<Cols>().transpose();
  }
  return m;
}

Vector3 JsonField::Vector3Value() const { return FixedVector<3>(); }
Wrench JsonField::Vector6Value() const { return FixedVector<6>(); }
Matrix3 JsonField::Matrix3Value() const { return FixedMatrix<3, 3>(); }
Eigen::Matrix<double, 6, 6> JsonField::Matrix6Value() const { return FixedMatrix<6, 6>(); }

bool JsonField::IsArrayOfArrays() const {
  return value_.is_array() && !value_.empty() && value_.front().is_array();
}

int ReadPyramidSides(const JsonField& field) {
  const long long sides = field.Integer();
  if (sides < kMinPyramidSides || sides > kMaxPyramidSides) {
    field.Fail("must be an integer in [" + std::to_string(kMinPyramidSides) + ", " +
               std::to_string(kMaxPyramidSides) + "] (got " + std::to_string(sides) + ")");
  }
  return static_cast<int>(sides);
}

double ReadFriction(const JsonField& field) {
  const double mu = field.Number();
  if (mu < 0) {
    std::ostringstream out;  // not std::to_string, which shows -1e-9 as "-0.000000"
    out << "must be >= 0 (got " << mu << ")";
    field.Fail(out.str());
  }
  return mu;
}

}  // namespace cfid::internal
