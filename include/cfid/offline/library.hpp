#pragma once
/// @file
/// The compiled library: every hypothesis's contacts, span form and face form, as one immutable
/// object and as a versioned, checksummed binary file (format in docs/library-format.md).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cfid/model/cone.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/offline/neighbours.hpp"
#include "cfid/offline/nesting.hpp"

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

/// The default limit on the contacts of one formation (CompileOptions::max_contacts). Each
/// contact adds a dominant-contact cone, a conversion as large as the formation's own.
inline constexpr std::size_t kDefaultMaxContacts = 32;

/// The default limit on the cone generators of one formation (CompileOptions::max_generators).
/// K generators in dimension 6 span a cone of the order of K^2 facets at most (the upper bound
/// theorem: (K-3)(K-4) for a pointed full-dimensional cone), and so does every intermediate cone
/// of the double description, spanned by some of them; the limit bounds the conversion's memory up
/// front (cddlib has no callback that could stop it midway).
inline constexpr std::size_t kDefaultMaxGenerators = 256;

/// A set of compiled hypotheses with unique names, in the order they were given, the nesting of
/// their cones and their neighbour graph. Immutable once built, so one library can serve several
/// threads.
///
/// Invariant: `nesting().size() == neighbours().size() == size()`.
class Library {
 public:
  Library() = default;
  /// @param nesting the nesting of the formations' cones (ComputeNesting)
  /// @param neighbours the formations' neighbour graph (ComputeNeighbours)
  /// @param dominant_share the share the formations' dominant-contact cones were built with
  /// @throws cfid::Error if two formations share a name, the nesting or the graph is of another
  ///   size, the share is not in (0, 1], or a formation has not one dominant-contact cone per
  ///   contact (none for one contact), each of its own cone's dimension.
  Library(std::vector<CompiledFormation> formations, Nesting nesting, NeighbourGraph neighbours,
          double dominant_share);

  const std::vector<CompiledFormation>& formations() const { return formations_; }
  [[nodiscard]] std::size_t size() const { return formations_.size(); }
  /// Which cones lie inside which, decided exactly (nesting.hpp).
  [[nodiscard]] const Nesting& nesting() const { return nesting_; }
  /// Which formations a contact state moves between (neighbours.hpp), for the tracker.
  [[nodiscard]] const NeighbourGraph& neighbours() const { return neighbours_; }
  /// The share the dominant-contact cones were built with (MakeDominantSpanForm).
  [[nodiscard]] double dominant_share() const { return dominant_share_; }

  /// Writes the library to `path` atomically (a temporary file in the same folder, flushed, then
  /// renamed over `path`): an interrupted or failed save leaves any existing file untouched.
  /// @throws cfid::Error naming `path` if it cannot be written.
  void Save(const std::string& path) const;

  /// Reads a library written by Save (format version 4), or by the version before labels (3:
  /// formations without labels).
  /// @throws cfid::Error naming `path` if the file is missing, foreign (wrong magic), of another
  ///   format version (versions 1 and 2, before the nesting relation and the neighbour graph,
  ///   included: recompile them), truncated, corrupt (checksum mismatch) or inconsistent (its
  ///   generators not its contacts' friction pyramids among them).
  [[nodiscard]] static Library Load(const std::string& path);

 private:
  std::vector<CompiledFormation> formations_;
  Nesting nesting_;
  NeighbourGraph neighbours_;
  double dominant_share_ = kDefaultDominantShare;
};

/// How to compile a set of hypotheses.
struct CompileOptions {
  /// The number system of the double description conversion.
  Arithmetic arithmetic = Arithmetic::kExact;
  /// The dominant-contact cones' share, in (0, 1].
  double dominant_share = kDefaultDominantShare;
  /// The number of formations compiled at once, >= 1. With more than one, CompileLibrary forks
  /// that many worker processes (not threads: cddlib keeps its scratch buffers in static
  /// variables, so a process holds one conversion at a time) and hands them the formations one
  /// at a time; the library is the same, byte for byte, for every value. Forking copies the
  /// calling process, so call it with more than one job only while no other thread of the
  /// process is inside cfid.
  unsigned jobs = 1;
  /// The most contacts a formation may have; one with more is refused before any conversion.
  std::size_t max_contacts = kDefaultMaxContacts;
  /// The most cone generators a formation may have (a contact has one per pyramid side, a
  /// frictionless one one); one with more is refused before any conversion.
  std::size_t max_generators = kDefaultMaxGenerators;
  /// Called after each hypothesis with (number done, total, name of the one just done), always
  /// from the calling thread, in the order the formations finish (file order for one job). May
  /// be empty.
  std::function<void(std::size_t, std::size_t, const std::string&)> progress;
};

/// Checks what CompileLibrary checks before its first conversion.
/// @throws cfid::Error if two hypotheses share a name, a formation has more contacts or cone
///   generators than `options.max_contacts` or `options.max_generators`, the dominant share is out
///   of range or `options.jobs` is 0.
void CheckCompileInput(const std::vector<ContactFormation>& hypotheses, const CompileOptions& options);

/// Compiles every hypothesis (MakeSpanForm then ComputeFaceForm, and the face forms of its
/// dominant-contact cones), then the nesting of their cones (ComputeNesting), on
/// `options.jobs` processes.
/// @throws cfid::Error as CheckCompileInput, or if a floating conversion fails its check: the
///   message names the hypothesis, and with several failing it is the first in file order's,
///   whatever the number of jobs.
[[nodiscard]] Library CompileLibrary(const std::vector<ContactFormation>& hypotheses,
                                     const CompileOptions& options = {});

/// The formations one process compiles when a compile is shared among processes (`cfid
/// compile` under MPI gives each rank some): their compiled form, which goes to the process
/// that writes the library in the library file's formation records (SerializeFormations), and
/// their exact face rows, which only the nesting test needs and which stay here, so that this
/// process decides the nesting's pairs whose outer cone is one of its own (NestedIn).
class FormationShare {
 public:
  FormationShare(const FormationShare&) = delete;
  FormationShare& operator=(const FormationShare&) = delete;
  FormationShare(FormationShare&&) noexcept;
  FormationShare& operator=(FormationShare&&) noexcept;

  /// An empty share.
  FormationShare();
  ~FormationShare();

  /// Compiles `formation`, the hypothesis at `index` in the file, as CompileLibrary does (with
  /// `options`' arithmetic and dominant share; `jobs` and `progress` are not used) and appends
  /// it to the share.
  /// @throws cfid::Error as CompileLibrary would for this formation; the share is unchanged.
  void Compile(const ContactFormation& formation, std::size_t index, const CompileOptions& options);

  /// The file indices of the share's formations, in the order they were compiled.
  [[nodiscard]] const std::vector<std::size_t>& indices() const { return indices_; }
  /// The share's compiled formations, in the same order.
  [[nodiscard]] const std::vector<CompiledFormation>& formations() const { return formations_; }

  /// The nesting's pairs whose outer cone is one of this share's: for the k-th formation of the
  /// share, the indices i != indices()[k] of `hypotheses` with `K_i ⊆ K_outer`, ascending. Of
  /// the formations other processes compiled it needs only their cones' dimensions, so a
  /// process never holds the whole compile.
  /// @param hypotheses every hypothesis of the compile, in file order (`hypotheses[indices()[k]]`
  ///   is the one compiled into `formations()[k]`)
  /// @param dimensions `dimensions[i]`: the dimension of hypothesis i's compiled cone
  ///   (`CompiledFormation::face.dimension()`)
  /// @throws cfid::Error if the two sizes differ, or an index of the share is not below them.
  [[nodiscard]] std::vector<std::vector<std::uint32_t>> NestedIn(const std::vector<ContactFormation>& hypotheses,
                                                                 const std::vector<int>& dimensions) const;

 private:
  struct ExactRows;
  std::vector<std::size_t> indices_;
  std::vector<CompiledFormation> formations_;
  std::unique_ptr<ExactRows> rows_;  // one entry per formation; empty for floating arithmetic
};

/// Each formation's cone dimension (`face.dimension()`), in order: what FormationShare::NestedIn
/// needs of the formations other processes compiled.
[[nodiscard]] std::vector<int> ConeDimensions(const std::vector<CompiledFormation>& formations);

/// Compiled formations as the library file stores them (its formation records, after a count;
/// docs/library-format.md), for sending between processes.
[[nodiscard]] std::string SerializeFormations(const std::vector<CompiledFormation>& formations);

/// The formations that SerializeFormations wrote, bit for bit.
/// @param source what the bytes came from, for messages
/// @throws cfid::Error naming `source` if the bytes are truncated, damaged or inconsistent.
[[nodiscard]] std::vector<CompiledFormation> ParseFormations(const std::string& bytes, const std::string& source);

/// The library of `formations` (in file order) with the nesting given by its columns and their
/// neighbour graph (ComputeNeighbours): the library CompileLibrary returns when `formations` and
/// `nested_in` come from FormationShare.
/// @param nested_in `nested_in[j]`: the formations i != j with `K_i ⊆ K_j`, ascending
///   (FormationShare::NestedIn)
/// @param dominant_share the share the formations' dominant-contact cones were built with
/// @throws cfid::Error if `nested_in` is not one ascending list of valid indices per formation,
///   or as the Library constructor.
[[nodiscard]] Library AssembleLibrary(std::vector<CompiledFormation> formations,
                                      const std::vector<std::vector<std::uint32_t>>& nested_in,
                                      double dominant_share);

}  // namespace cfid
