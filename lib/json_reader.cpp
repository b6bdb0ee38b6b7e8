#include "json_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "cfid/error.hpp"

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

}  // namespace

nlohmann::json JsonField::ParseFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw Error(path + ": cannot read");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": invalid JSON: " + WithoutExceptionTag(e.what()));
  }
}

JsonField::JsonField(const nlohmann::json& value, std::string source, std::string path)
    : value_(value), source_(std::move(source)), path_(std::move(path)) {}

void JsonField::Fail(const std::string& problem) const {
  throw Error(source_ + ": " + (path_.empty() ? std::string("top level") : path_) + ": " + problem);
}

void JsonField::FailAt(const std::string& key, const std::string& problem) const {
  throw Error(source_ + ": " + (path_.empty() ? key : path_ + "." + key) + ": " + problem);
}

void JsonField::RequireObject(std::initializer_list<const char*> allowed) const {
  if (!value_.is_object()) Fail(std::string("must be an object, not ") + TypeName(value_));
  for (const auto& item : value_.items()) {
    const bool known = std::any_of(allowed.begin(), allowed.end(),
                                   [&](const char* key) { return item.key() == key; });
    if (!known) {
      std::string keys;
      for (const char* key : allowed) keys += std::string(keys.empty() ? "" : ", ") + key;
      Fail("unknown field \"" + item.key() + "\" (expected one of: " + keys + ")");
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

}  // namespace cfid::internal
