#pragma once
// Reading cfid's JSON input files with messages that name the file, the field and the problem.
// Private to lib/.

#include <initializer_list>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cfid/common/error.hpp"
#include "cfid/model/wrench.hpp"

namespace cfid::internal {

/// `text` as a JSON string literal: quoted, with control characters escaped, so that a message
/// quoting it stays on one line.
[[nodiscard]] std::string Quoted(const std::string& text);

/// A JSON value together with where it came from: the file and the path of the field in it
/// (`hypotheses[2].contacts[0].normal`). Every accessor checks the value's type and range and
/// throws cfid::Error as `FILE: PATH: problem` when it is wrong.
class JsonField {
 public:
  /// Parses `text`, the whole of what `source` names. @throws cfid::Error if it is not JSON.
  [[nodiscard]] static nlohmann::json Parse(const std::string& text, const std::string& source);

  JsonField(const nlohmann::json& value, std::string source, std::string path = "");

  /// Requires an object whose keys are all in `allowed` (a misspelt key is an error, not ignored).
  void RequireObject(std::initializer_list<const char*> allowed) const;
  [[nodiscard]] bool Has(const char* key) const;
  /// The member `key`, which must exist. @pre RequireObject was called.
  [[nodiscard]] JsonField operator[](const char* key) const;
  /// The member `key` if present.
  [[nodiscard]] std::optional<JsonField> Optional(const char* key) const;

  /// Requires an array, and a non-empty one when `non_empty`; returns its size.
  std::size_t RequireArray(bool non_empty) const;
  /// Element `i` of an array. @pre RequireArray was called and i < its size.
  [[nodiscard]] JsonField operator[](std::size_t i) const;

  [[nodiscard]] std::string String() const;
  [[nodiscard]] double Number() const;  // finite
  [[nodiscard]] long long Integer() const;
  [[nodiscard]] Vector3 Vector3Value() const;
  [[nodiscard]] Wrench Vector6Value() const;
  [[nodiscard]] Matrix3 Matrix3Value() const;
  [[nodiscard]] Eigen::Matrix<double, 6, 6> Matrix6Value() const;
  [[nodiscard]] bool IsArrayOfArrays() const;

  [[noreturn]] void Fail(const std::string& problem) const;
  /// Fails at the member `key` of this object, whether or not it exists.
  [[noreturn]] void FailAt(const std::string& key, const std::string& problem) const;
  /// Fails with a checker's `FIELD: problem` message at FIELD below this value, or here when the
  /// message names no field.
  [[noreturn]] void FailAtNamedField(const std::string& field_problem) const;
  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }

 private:
  template <int Rows>
  Eigen::Matrix<double, Rows, 1> FixedVector() const;
  template <int Rows, int Cols>
  Eigen::Matrix<double, Rows, Cols> FixedMatrix() const;

  const nlohmann::json& value_;
  std::string source_;
  std::string path_;
};

/// Runs `make`, reporting a cfid::Error it throws at `field`: a message `FIELD: problem` at FIELD
/// below `field` (JsonField::FailAtNamedField), any other message at `field` itself.
template <typename Make>
auto AtField(const JsonField& field, Make&& make) -> decltype(make()) {
  try {
    return make();
  } catch (const Error& e) {
    field.FailAtNamedField(e.what());
  }
}

/// A pyramid side count `m_j`: an integer in [kMinPyramidSides, kMaxPyramidSides].
[[nodiscard]] int ReadPyramidSides(const JsonField& field);

/// A friction coefficient `mu_j`: a finite number >= 0.
[[nodiscard]] double ReadFriction(const JsonField& field);

}  // namespace cfid::internal
