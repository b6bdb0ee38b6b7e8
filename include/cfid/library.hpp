#pragma once
/// @file
/// The compiled library: every hypothesis's contacts, span form and face form, as one immutable
/// object and as a versioned, checksummed binary file (format in docs/library-format.md).

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "cfid/cone.hpp"
#include "cfid/contact.hpp"
#include "cfid/double_description.hpp"
#include "cfid/nesting.hpp"

namespace cfid {

/// One hypothesis after the offline compile.
///
/// Invariant: `span` is MakeSpanForm(formation) and `face` its face form, computed in
/// `arithmetic`; `dominant` holds, for a formation of two or more contacts, the face form of
/// each contact's dominant-contact cone (ComputeDominantFaceForm, with the library's dominant
/// share), in contact order, each of `face`'s dimension, and is empty for one contact.
struct CompiledFormation {
  ContactFormation formation;
  SpanForm span;
  FaceForm face;
  Arithmetic arithmetic;
  std::vector<FaceForm> dominant;
};

/// The default dominant share (CompileOptions::dominant_share): in a dominant-contact cone the
/// other contacts together bear at most this share of the dominant one's normal force. Chosen by
/// measurement (docs/results.md).
inline constexpr double kDefaultDominantShare = 0.05;

/// A set of compiled hypotheses with unique names, in the order they were given, and the nesting
/// of their cones. Immutable once built, so one library can serve several threads.
///
/// Invariant: `nesting().size() == size()`.
class Library {
 public:
  Library() = default;
  /// @param nesting the nesting of the formations' cones (ComputeNesting)
  /// @param dominant_share the share the formations' dominant-contact cones were built with
  /// @throws cfid::Error if two formations share a name, the nesting is of another size, the
  ///   share is not in (0, 1], or a formation has not one dominant-contact cone per contact
  ///   (none for one contact), each of its own cone's dimension.
  Library(std::vector<CompiledFormation> formations, Nesting nesting, double dominant_share);

  const std::vector<CompiledFormation>& formations() const { return formations_; }
  [[nodiscard]] std::size_t size() const { return formations_.size(); }
  /// Which cones lie inside which, decided exactly (nesting.hpp).
  [[nodiscard]] const Nesting& nesting() const { return nesting_; }
  /// The share the dominant-contact cones were built with (MakeDominantSpanForm).
  [[nodiscard]] double dominant_share() const { return dominant_share_; }

  /// Writes the library to `path` atomically (a temporary file in the same folder, flushed, then
  /// renamed over `path`): an interrupted or failed save leaves any existing file untouched.
  /// @throws cfid::Error naming `path` if it cannot be written.
  void Save(const std::string& path) const;

  /// Reads a library written by Save.
  /// @throws cfid::Error naming `path` if the file is missing, foreign (wrong magic), of another
  ///   format version (version 1, before the nesting relation, included: recompile it),
  ///   truncated, corrupt (checksum mismatch) or inconsistent.
  [[nodiscard]] static Library Load(const std::string& path);

 private:
  std::vector<CompiledFormation> formations_;
  Nesting nesting_;
  double dominant_share_ = kDefaultDominantShare;
};

/// How to compile a set of hypotheses.
struct CompileOptions {
  /// The number system of the double description conversion.
  Arithmetic arithmetic = Arithmetic::kExact;
  /// The dominant-contact cones' share, in (0, 1].
  double dominant_share = kDefaultDominantShare;
  /// Called after each hypothesis with (number done, total, name of the one just done). May be
  /// empty.
  std::function<void(std::size_t, std::size_t, const std::string&)> progress;
};

/// Compiles every hypothesis (MakeSpanForm then ComputeFaceForm, and the face forms of its
/// dominant-contact cones), then the nesting of their cones (ComputeNesting).
/// @throws cfid::Error if two hypotheses share a name, the dominant share is out of range, or a
///   floating conversion fails its check; the message names the hypothesis.
[[nodiscard]] Library CompileLibrary(const std::vector<ContactFormation>& hypotheses,
                                     const CompileOptions& options = {});

}  // namespace cfid
