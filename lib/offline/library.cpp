#include "cfid/offline/library.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <set>
#include <sstream>

#include <zlib.h>

#include "cfid/common/error.hpp"
#include "common/file_io.hpp"
#include "offline/exact_face_form.hpp"
#include "offline/nesting_exact.hpp"
#include "offline/parallel_compile.hpp"
#include "offline/parsers.hpp"

namespace cfid {
namespace {

// File layout (docs/library-format.md): a 32-byte header, then the payload.
constexpr char kMagic[8] = {'C', 'F', 'I', 'D', 'L', 'I', 'B', '\0'};
constexpr std::uint32_t kFormatVersion = 4;
// Version 1 had no nesting relation, version 2 no neighbour graph.
constexpr std::uint32_t kVersionBeforeNesting = 1;
constexpr std::uint32_t kVersionBeforeNeighbours = 2;
// Version 3 is version 4 without the labels: read as formations without one.
constexpr std::uint32_t kVersionBeforeLabels = 3;
constexpr std::size_t kHeaderSize = 32;

// A hypothesis name as messages quote it: control characters (possible in a damaged file) become
// '?', so that a message stays on one line.
std::string Printable(const std::string& name) {
  std::string out = "'" + name + "'";
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return out;
}

std::uint32_t Crc32(const std::string& bytes) {
  return static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

// Little-endian writer, whatever the host's byte order.
class ByteWriter {
 public:
  void U8(std::uint8_t v) { bytes_.push_back(static_cast<char>(v)); }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) U8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) U8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void F64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    U64(bits);
  }
  void String(const std::string& s) {
    U32(static_cast<std::uint32_t>(s.size()));
    bytes_ += s;
  }
  template <typename Matrix>
  void Doubles(const Matrix& m) {  // element by element, in the matrix's storage order
    for (Eigen::Index i = 0; i < m.size(); ++i) F64(m.data()[i]);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

// Reader of the payload; every read is bounds-checked, so a damaged file is an error, not a crash.
class ByteReader {
 public:
  ByteReader(const std::string& bytes, const std::string& path, const char* kind = "library file")
      : bytes_(bytes), path_(path), kind_(kind) {}
  std::uint8_t U8() {
    Need(1);
    return static_cast<std::uint8_t>(bytes_[offset_++]);
  }
  std::uint32_t U32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(U8()) << (8 * i);
    return v;
  }
  std::uint64_t U64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(U8()) << (8 * i);
    return v;
  }
  double F64() {
    const std::uint64_t bits = U64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) Fail("a stored number is not finite");
    return v;
  }
  std::string String() {
    const std::uint32_t size = U32();
    Need(size);
    std::string s = bytes_.substr(offset_, size);
    offset_ += size;
    return s;
  }
  // A count of items of `item_bytes` each, checked against what is left so a damaged count
  // cannot make the reader allocate without bound.
  std::uint32_t Count(std::size_t item_bytes) {
    const std::uint32_t count = U32();
    if (static_cast<std::uint64_t>(count) * item_bytes > bytes_.size() - offset_) {
      Fail("a stored count exceeds the file size");
    }
    return count;
  }
  template <typename Matrix>
  void Doubles(Matrix& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = F64();
  }
  bool AtEnd() const { return offset_ == bytes_.size(); }
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(path_ + ": corrupt " + kind_ + ": " + what);
  }

 private:
  void Need(std::size_t n) const {
    if (n > bytes_.size() - offset_) Fail("unexpected end of data");
  }
  const std::string& bytes_;
  const std::string& path_;
  const char* kind_;
  std::size_t offset_ = 0;
};

void WriteFormation(ByteWriter& out, const CompiledFormation& compiled) {
  out.String(compiled.formation.name());
  out.String(compiled.formation.label());
  out.U8(compiled.arithmetic == Arithmetic::kExact ? 0 : 1);
  out.U32(static_cast<std::uint32_t>(compiled.formation.contacts().size()));
  for (const Contact& c : compiled.formation.contacts()) {
    out.U8(static_cast<std::uint8_t>(c.type));
    out.Doubles(c.point);
    out.Doubles(c.normal);
    out.F64(c.mu);
    out.U32(static_cast<std::uint32_t>(c.pyramid_sides));
    out.U8(c.tangent.has_value() ? 1 : 0);
    out.Doubles(c.tangent.value_or(Vector3::Zero()));
  }
  const std::optional<Vector3>& offset = compiled.formation.orientation_offset();
  out.U8(offset.has_value() ? 1 : 0);
  out.Doubles(offset.value_or(Vector3::Zero()));
  out.U32(static_cast<std::uint32_t>(compiled.span.generators.cols()));
  out.Doubles(compiled.span.generators);
  out.U32(static_cast<std::uint32_t>(compiled.face.inequalities().rows()));
  out.Doubles(compiled.face.inequalities());
  out.U32(static_cast<std::uint32_t>(compiled.face.equalities().rows()));
  out.Doubles(compiled.face.equalities());
  out.U32(static_cast<std::uint32_t>(compiled.dominant.size()));
  for (const FaceForm& f : compiled.dominant) {
    out.U32(static_cast<std::uint32_t>(f.inequalities().rows()));
    out.Doubles(f.inequalities());
    out.U32(static_cast<std::uint32_t>(f.equalities().rows()));
    out.Doubles(f.equalities());
  }
}

constexpr std::size_t kContactBytes = 1 + 3 * 8 + 3 * 8 + 8 + 4 + 1 + 3 * 8;
// How far a stored generator may be from the one its contacts give, relative to their size: the
// pyramid edges' cos and sin may round differently in another machine's libm (an ulp or two),
// far below this; a corrupt value is far above it.
constexpr double kGeneratorTolerance = 1e-9;
constexpr std::size_t kRowBytes = 6 * 8;

// A formation's record in a file of format `version` (3 or 4).
CompiledFormation ReadFormation(ByteReader& in, std::uint32_t version) {
  std::string name = in.String();
  std::string label = version > kVersionBeforeLabels ? in.String() : std::string();
  const std::uint8_t arithmetic = in.U8();
  if (arithmetic > 1) in.Fail("unknown arithmetic code");
  std::vector<Contact> contacts(in.Count(kContactBytes));
  for (Contact& c : contacts) {
    const std::uint8_t type = in.U8();
    if (type > 2) in.Fail("unknown contact type code");
    c.type = static_cast<ContactType>(type);
    in.Doubles(c.point);
    in.Doubles(c.normal);
    c.mu = in.F64();
    c.pyramid_sides = static_cast<int>(in.U32());
    const bool has_tangent = in.U8() != 0;
    Vector3 tangent;
    in.Doubles(tangent);
    if (has_tangent) c.tangent = tangent;
  }
  const std::uint8_t has_offset = in.U8();
  if (has_offset > 1) in.Fail("hypothesis " + Printable(name) + ": unknown orientation-offset flag");
  Vector3 offset;
  in.Doubles(offset);
  GeneratorMatrix generators(6, in.Count(kRowBytes));
  in.Doubles(generators);
  RowMatrix inequalities(in.Count(kRowBytes), 6);
  in.Doubles(inequalities);
  RowMatrix equalities(in.Count(kRowBytes), 6);
  in.Doubles(equalities);
  std::vector<std::pair<RowMatrix, RowMatrix>> dominant(in.Count(8));
  for (auto& [A, E] : dominant) {
    A.resize(in.Count(kRowBytes), 6);
    in.Doubles(A);
    E.resize(in.Count(kRowBytes), 6);
    in.Doubles(E);
  }
  std::optional<ContactFormation> formation;
  std::vector<FaceForm> dominant_faces;
  std::optional<FaceForm> face;
  try {
    formation.emplace(name, std::move(contacts), has_offset != 0 ? std::optional<Vector3>(offset) : std::nullopt,
                      std::move(label));
    for (auto& [A, E] : dominant) dominant_faces.emplace_back(std::move(A), std::move(E));
    face.emplace(std::move(inequalities), std::move(equalities));
  } catch (const Error& e) {
    in.Fail("hypothesis " + Printable(name) + ": " + e.what());
  }
  if (generators.cols() != formation->generator_count()) {
    in.Fail("hypothesis " + Printable(name) + " has a generator count that does not match its contacts");
  }
  // The generators are its contacts' friction pyramids, computed again here: a checksummed
  // file whose generators are not (rewritten with a matching CRC) would otherwise reach the
  // identifier's geometry with wrenches of any size.
  const GeneratorMatrix expected = MakeSpanForm(*formation).generators;
  if (!((generators - expected).cwiseAbs().maxCoeff() <= kGeneratorTolerance * (1 + expected.cwiseAbs().maxCoeff()))) {
    in.Fail("hypothesis " + Printable(name) + " has generators that are not its contacts' friction pyramids");
  }
  return CompiledFormation{std::move(*formation), SpanForm{std::move(generators)}, std::move(*face),
                           arithmetic == 0 ? Arithmetic::kExact : Arithmetic::kFloating, std::move(dominant_faces)};
}


void RequireNewName(std::set<std::string>& seen, const std::string& name) {
  CFID_THROW_UNLESS(seen.insert(name).second, "duplicate hypothesis name " + Printable(name));
}

}  // namespace

Library::Library(std::vector<CompiledFormation> formations, Nesting nesting, NeighbourGraph neighbours,
                 double dominant_share)
    : formations_(std::move(formations)),
      nesting_(std::move(nesting)),
      neighbours_(std::move(neighbours)),
      dominant_share_(dominant_share) {
  CFID_THROW_UNLESS(dominant_share > 0 && dominant_share <= 1, "the dominant share must be in (0, 1]");
  std::set<std::string> names;
  for (const CompiledFormation& f : formations_) {
    RequireNewName(names, f.formation.name());
    const std::size_t n = f.formation.contacts().size();
    CFID_THROW_UNLESS(f.dominant.size() == (n >= 2 ? n : 0),
                      "hypothesis " + Printable(f.formation.name()) + " has " + std::to_string(f.dominant.size()) +
                          " dominant-contact cones for its " + std::to_string(n) + " contacts");
    // A dominant-contact cone spans its formation's hull (its generators are contact j's edges
    // and each other edge plus a multiple of j's normal, which j's edges span).
    for (const FaceForm& d : f.dominant) {
      CFID_THROW_UNLESS(d.dimension() == f.face.dimension(),
                        "hypothesis " + Printable(f.formation.name()) + " has a dominant-contact cone of dimension " +
                            std::to_string(d.dimension()) + " in its cone of dimension " +
                            std::to_string(f.face.dimension()));
    }
  }
  CFID_THROW_UNLESS(nesting_.size() == formations_.size(),
                    "the nesting relation is of " + std::to_string(nesting_.size()) +
                        " cones, the library has " + std::to_string(formations_.size()));
  CFID_THROW_UNLESS(neighbours_.size() == formations_.size(),
                    "the neighbour graph is of " + std::to_string(neighbours_.size()) +
                        " formations, the library has " + std::to_string(formations_.size()));
}

void Library::Save(const std::string& path) const {
  ByteWriter payload;
  payload.F64(dominant_share_);
  payload.U32(static_cast<std::uint32_t>(formations_.size()));
  for (const CompiledFormation& f : formations_) WriteFormation(payload, f);
  for (std::size_t i = 0; i < formations_.size(); ++i) {
    const std::vector<std::uint32_t>& containers = nesting_.containers(i);
    payload.U32(static_cast<std::uint32_t>(containers.size()));
    for (std::uint32_t j : containers) payload.U32(j);
  }
  for (std::size_t i = 0; i < formations_.size(); ++i) {
    const std::vector<std::uint32_t>& adjacent = neighbours_.neighbours(i);
    payload.U32(static_cast<std::uint32_t>(adjacent.size()));
    for (std::uint32_t j : adjacent) payload.U32(j);
  }

  ByteWriter file;
  file.bytes().append(kMagic, sizeof kMagic);
  file.U32(kFormatVersion);
  file.U32(0);  // flags, reserved
  file.U64(payload.bytes().size());
  file.U32(Crc32(payload.bytes()));
  file.U32(0);  // reserved, keeps the payload 8-byte aligned
  file.bytes() += payload.bytes();
  internal::WriteFileAtomically(path, file.bytes(), "library file");
}

Library Library::Load(const std::string& path) {
  return internal::ParseLibrary(internal::ReadWholeFile(path, "library file"), path);
}

namespace internal {

Library ParseLibrary(const std::string& bytes, const std::string& path) {
  if (bytes.empty()) throw Error(path + ": empty file, not a cfid library file");
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw Error(path + ": not a cfid library file (wrong magic bytes)");
  }
  if (bytes.size() < kHeaderSize) throw Error(path + ": truncated library file (incomplete header)");
  const std::string header = bytes.substr(0, kHeaderSize);
  ByteReader head(header, path);
  head.U64();  // magic, checked above
  const std::uint32_t version = head.U32();
  if (version == kVersionBeforeNesting) {
    throw Error(path + ": library format version 1 has no nesting relation, which this cfid "
                "needs (it reads version " + std::to_string(kFormatVersion) +
                "); recompile the hypotheses with cfid compile");
  }
  if (version == kVersionBeforeNeighbours) {
    throw Error(path + ": library format version 2 has no neighbour graph, which this cfid "
                "needs (it reads version " + std::to_string(kFormatVersion) +
                "); recompile the hypotheses with cfid compile");
  }
  if (version != kFormatVersion && version != kVersionBeforeLabels) {
    throw Error(path + ": library format version " + std::to_string(version) +
                " is not supported (this cfid reads versions " + std::to_string(kFormatVersion) + " and " +
                std::to_string(kVersionBeforeLabels) +
                "); recompile the hypotheses");
  }
  const std::uint32_t flags = head.U32();
  const std::uint64_t payload_size = head.U64();
  const std::uint32_t checksum = head.U32();
  // Outside the checksum, so a damaged flag or reserved byte is caught only here.
  if (flags != 0 || head.U32() != 0) {
    throw Error(path + ": corrupt library file: the header's reserved fields are not zero");
  }
  if (bytes.size() - kHeaderSize < payload_size) {
    throw Error(path + ": truncated library file (" + std::to_string(bytes.size()) + " bytes, " +
                std::to_string(kHeaderSize + payload_size) + " expected)");
  }
  if (bytes.size() - kHeaderSize > payload_size) {
    throw Error(path + ": corrupt library file: trailing bytes after the payload");
  }
  const std::string payload = bytes.substr(kHeaderSize);
  if (Crc32(payload) != checksum) throw Error(path + ": corrupt library file (checksum mismatch)");

  ByteReader in(payload, path);
  const double dominant_share = in.F64();
  std::vector<CompiledFormation> formations;
  const std::uint32_t count = in.Count(1);
  formations.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) formations.push_back(ReadFormation(in, version));
  auto read_lists = [&] {
    std::vector<std::vector<std::uint32_t>> lists(count);
    for (std::vector<std::uint32_t>& list : lists) {
      list.resize(in.Count(4));
      for (std::uint32_t& j : list) j = in.U32();
    }
    return lists;
  };
  std::vector<std::vector<std::uint32_t>> containers = read_lists();
  std::vector<std::vector<std::uint32_t>> neighbours = read_lists();
  if (!in.AtEnd()) in.Fail("trailing bytes after the neighbour graph");
  try {
    return Library(std::move(formations), Nesting(std::move(containers)), NeighbourGraph(std::move(neighbours)),
                   dominant_share);
  } catch (const Error& e) {
    in.Fail(e.what());
  }
}

}  // namespace internal

void CheckCompileInput(const std::vector<ContactFormation>& hypotheses, const CompileOptions& options) {
  std::set<std::string> names;
  for (const ContactFormation& formation : hypotheses) {
    RequireNewName(names, formation.name());
    const std::size_t contacts = formation.contacts().size();
    CFID_THROW_UNLESS(contacts <= options.max_contacts,
                      "hypothesis " + Printable(formation.name()) + ": " + std::to_string(contacts) +
                          " contacts, more than the limit of " + std::to_string(options.max_contacts) +
                          " per formation (--max-contacts raises it)");
    const auto generators = static_cast<std::size_t>(formation.generator_count());
    CFID_THROW_UNLESS(generators <= options.max_generators,
                      "hypothesis " + Printable(formation.name()) + ": " + std::to_string(generators) +
                          " cone generators, more than the limit of " + std::to_string(options.max_generators) +
                          " per formation (--max-generators raises it)");
  }
  CFID_THROW_UNLESS(options.dominant_share > 0 && options.dominant_share <= 1,
                    "the dominant share must be in (0, 1] (got " + std::to_string(options.dominant_share) + ")");
  CFID_THROW_UNLESS(options.jobs >= 1, "the number of compile jobs must be at least 1");
}

Library CompileLibrary(const std::vector<ContactFormation>& hypotheses, const CompileOptions& options) {
  CheckCompileInput(hypotheses, options);  // before the first conversion, not after the last
  if (options.jobs > 1 && hypotheses.size() > 1) return internal::CompileInProcesses(hypotheses, options);
  FormationShare share;
  for (std::size_t i = 0; i < hypotheses.size(); ++i) {
    share.Compile(hypotheses[i], i, options);
    if (options.progress) options.progress(i + 1, hypotheses.size(), hypotheses[i].name());
  }
  return AssembleLibrary(share.formations(), share.NestedIn(hypotheses, ConeDimensions(share.formations())),
                         options.dominant_share);
}

struct FormationShare::ExactRows {
  std::vector<std::optional<internal::RationalFaceRows>> rows;
};

FormationShare::FormationShare() : rows_(std::make_unique<ExactRows>()) {}
FormationShare::~FormationShare() = default;
FormationShare::FormationShare(FormationShare&&) noexcept = default;
FormationShare& FormationShare::operator=(FormationShare&&) noexcept = default;

void FormationShare::Compile(const ContactFormation& formation, std::size_t index, const CompileOptions& options) {
  std::optional<internal::RationalFaceRows> rows;
  std::optional<FaceForm> face;
  std::vector<FaceForm> dominant;
  try {
    if (options.arithmetic == Arithmetic::kExact) {
      rows = internal::ExactFaceRows(formation, internal::ExactMethod::kAuto);
    }
    face = rows.has_value() ? internal::OnlineFaceForm(formation, *rows) : ComputeFaceForm(formation, options.arithmetic);
    dominant = ComputeDominantFaceForms(formation, options.dominant_share);
  } catch (const Error& e) {
    // cddlib's failures do not know the formation; a compile of many must say which one failed.
    throw Error("hypothesis " + Printable(formation.name()) + ": " + e.what());
  }
  CompiledFormation compiled{formation, MakeSpanForm(formation), std::move(*face), options.arithmetic,
                             std::move(dominant)};
  // Appended only once everything is computed, so a failure leaves the share as it was.
  formations_.reserve(formations_.size() + 1);
  indices_.reserve(indices_.size() + 1);
  rows_->rows.reserve(rows_->rows.size() + 1);
  formations_.push_back(std::move(compiled));
  indices_.push_back(index);
  rows_->rows.push_back(std::move(rows));
}

std::vector<std::vector<std::uint32_t>> FormationShare::NestedIn(const std::vector<ContactFormation>& hypotheses,
                                                                 const std::vector<int>& dimensions) const {
  CFID_THROW_UNLESS(dimensions.size() == hypotheses.size(),
                    std::to_string(dimensions.size()) + " cone dimensions for the " +
                        std::to_string(hypotheses.size()) + " hypotheses of the compile");
  std::vector<internal::NestingColumn> columns;
  columns.reserve(indices_.size());
  for (std::size_t k = 0; k < indices_.size(); ++k) {
    CFID_THROW_UNLESS(indices_[k] < hypotheses.size(), "formation index " + std::to_string(indices_[k]) +
                                                           " of the share is beyond the " +
                                                           std::to_string(hypotheses.size()) +
                                                           " formations of the compile");
    columns.push_back(internal::NestingColumn{&formations_[k], indices_[k], rows_->rows[k]});
  }
  return internal::ComputeNestedIn(hypotheses, dimensions, std::move(columns));
}

std::vector<int> ConeDimensions(const std::vector<CompiledFormation>& formations) {
  std::vector<int> dimensions;
  dimensions.reserve(formations.size());
  for (const CompiledFormation& f : formations) dimensions.push_back(f.face.dimension());
  return dimensions;
}

std::string SerializeFormations(const std::vector<CompiledFormation>& formations) {
  ByteWriter out;
  out.U32(static_cast<std::uint32_t>(formations.size()));
  for (const CompiledFormation& f : formations) WriteFormation(out, f);
  return std::move(out.bytes());
}

std::vector<CompiledFormation> ParseFormations(const std::string& bytes, const std::string& source) {
  ByteReader in(bytes, source, "formation data");
  std::vector<CompiledFormation> formations;
  const std::uint32_t count = in.Count(1);
  formations.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) formations.push_back(ReadFormation(in, kFormatVersion));
  if (!in.AtEnd()) in.Fail("trailing bytes after the formations");
  return formations;
}

Library AssembleLibrary(std::vector<CompiledFormation> formations,
                        const std::vector<std::vector<std::uint32_t>>& nested_in, double dominant_share) {
  CFID_THROW_UNLESS(nested_in.size() == formations.size(),
                    "the nesting has " + std::to_string(nested_in.size()) + " columns for " +
                        std::to_string(formations.size()) + " formations");
  // Transposed column by column in ascending order, each container list comes out ascending.
  std::vector<std::vector<std::uint32_t>> containers(formations.size());
  for (std::size_t j = 0; j < nested_in.size(); ++j) {
    for (std::size_t k = 0; k < nested_in[j].size(); ++k) {
      const std::uint32_t i = nested_in[j][k];
      CFID_THROW_UNLESS(i < formations.size() && i != j && (k == 0 || nested_in[j][k - 1] < i),
                        "the nesting column of formation " + std::to_string(j) +
                            " is not an ascending list of other formations");
      containers[i].push_back(static_cast<std::uint32_t>(j));
    }
  }
  std::vector<ContactFormation> contacts;
  contacts.reserve(formations.size());
  for (const CompiledFormation& f : formations) contacts.push_back(f.formation);
  NeighbourGraph neighbours = ComputeNeighbours(contacts);
  return Library(std::move(formations), Nesting(std::move(containers)), std::move(neighbours), dominant_share);
}

}  // namespace cfid
