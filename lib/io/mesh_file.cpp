#include "io/mesh_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <optional>
#include <tuple>
#include <unordered_set>
#include <utility>

#include "cfid/common/error.hpp"
#include "common/file_io.hpp"

namespace cfid::internal {
namespace {

// The words of a text file and the line each is on. Comments ('#' to the end of the line) are
// skipped in the formats that have them.
class Words {
 public:
  Words(std::string_view text, bool hash_comments) : text_(text), hash_comments_(hash_comments) {}

  /// The next word, empty at the end of the text.
  std::string_view Next() {
    while (position_ < text_.size()) {
      const char c = text_[position_];
      if (c == '\n') {
        ++line_;
      } else if (hash_comments_ && c == '#') {
        SkipRestOfLine();
        continue;
      } else if (!IsSpace(c)) {
        break;
      }
      ++position_;
    }
    // The end of the file is on the last line, not on the empty one after its final newline.
    word_line_ = position_ == text_.size() && !text_.empty() && text_.back() == '\n' ? line_ - 1 : line_;
    const std::size_t start = position_;
    while (position_ < text_.size() && !IsSpace(text_[position_])) ++position_;
    return text_.substr(start, position_ - start);
  }

  /// The next word if it is on the line of the last one, empty otherwise.
  std::string_view NextOnLine() {
    while (position_ < text_.size() && text_[position_] != '\n' && IsSpace(text_[position_])) ++position_;
    if (position_ == text_.size() || text_[position_] == '\n' || (hash_comments_ && text_[position_] == '#')) {
      return {};
    }
    return Next();
  }

  /// Moves past the end of the current line.
  void SkipRestOfLine() {
    const std::size_t end = text_.find('\n', position_);
    position_ = end == std::string_view::npos ? text_.size() : end;
  }

  /// The line of the last word Next returned, from 1.
  [[nodiscard]] int line() const { return word_line_; }
  /// Whether the text is read to its end.
  [[nodiscard]] bool AtEnd() const { return position_ == text_.size(); }
  /// Where the text after the current line starts (for PLY's binary body).
  [[nodiscard]] std::size_t StartOfNextLine() const {
    const std::size_t end = text_.find('\n', position_);
    return end == std::string_view::npos ? text_.size() : end + 1;
  }

 private:
  static bool IsSpace(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

  std::string_view text_;
  bool hash_comments_;
  std::size_t position_ = 0;
  int line_ = 1;
  int word_line_ = 1;
};

std::string Quoted(std::string_view word) {
  constexpr std::size_t kShown = 40;
  std::string shown(word.substr(0, kShown));
  for (char& c : shown) {
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  }
  return "'" + shown + (word.size() > kShown ? "...'" : "'");
}

// Distinct vertices in the order they first appear.
class VertexSet {
 public:
  void Add(double x, double y, double z) {
    // + 0.0 makes -0.0 the same vertex as 0.0.
    const Vector3 v(x + 0.0, y + 0.0, z + 0.0);
    if (seen_.insert(Key{v.x(), v.y(), v.z()}).second) vertices_.push_back(v);
  }
  [[nodiscard]] std::vector<Vector3> Take(const std::string& source) && {
    CFID_THROW_UNLESS(!vertices_.empty(), source + ": the mesh has no vertices");
    return std::move(vertices_);
  }

 private:
  using Key = std::array<double, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::size_t h = 0;
      for (double c : k) h = h * 1000003u ^ std::hash<double>{}(c);
      return h;
    }
  };
  std::unordered_set<Key, KeyHash> seen_;
  std::vector<Vector3> vertices_;
};

// One reader per file: its messages start with the source and the line.
class TextReader {
 public:
  TextReader(std::string_view text, bool hash_comments, const std::string& source)
      : words_(text, hash_comments), source_(source) {}

  Words& words() { return words_; }

  // What a reader found instead of what it expected: `word`, or where the words ran out.
  [[nodiscard]] std::string Found(std::string_view word) const {
    if (!word.empty()) return Quoted(word);
    return words_.AtEnd() ? "the end of the file" : "the end of the line";
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    throw Error(source_ + ": line " + std::to_string(words_.line()) + ": " + problem);
  }

  double Number(std::string_view word, const char* what) const {
    // from_chars takes no leading '+', which some writers put before positive numbers.
    std::string_view digits = word;
    if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-') digits.remove_prefix(1);
    double value = 0;
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (word.empty() || error != std::errc() || end != digits.data() + digits.size() || !std::isfinite(value)) {
      Fail(std::string(what) + ": expected a finite number, found " + Found(word));
    }
    return value;
  }

  // Three coordinates on the current line.
  void Point(VertexSet& vertices, const char* what) {
    const double x = Number(words_.NextOnLine(), what);
    const double y = Number(words_.NextOnLine(), what);
    const double z = Number(words_.NextOnLine(), what);
    vertices.Add(x, y, z);
  }

  void Expect(std::string_view keyword) {
    const std::string_view word = words_.Next();
    if (word != keyword) {
      Fail("expected '" + std::string(keyword) + "', found " + Found(word));
    }
  }

  // A count on the current line that the rest of the file must hold.
  std::uint64_t Count(std::string_view word, const char* what) const {
    std::uint64_t value = 0;
    const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), value);
    if (word.empty() || error != std::errc() || end != word.data() + word.size()) {
      Fail(std::string(what) + ": expected a count, found " + Found(word));
    }
    return value;
  }

 private:
  Words words_;
  const std::string& source_;
};

std::vector<Vector3> ParseObj(std::string_view text, const std::string& source) {
  TextReader reader(text, /*hash_comments=*/true, source);
  VertexSet vertices;
  // Only `v x y z [w]` lines hold positions; a colour after them (`v x y z r g b`) is skipped.
  for (std::string_view word = reader.words().Next(); !word.empty(); word = reader.words().Next()) {
    if (word == "v") reader.Point(vertices, "v");
    reader.words().SkipRestOfLine();
  }
  return std::move(vertices).Take(source);
}

// C++17's std::bit_cast.
template <class To, class From>
To BitCast(const From& from) {
  static_assert(sizeof(To) == sizeof(From));
  To to;
  std::memcpy(&to, &from, sizeof to);
  return to;
}

std::uint32_t LittleEndian32(const unsigned char* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
}

// Binary STL: an 80-byte header, the triangle count (uint32), then 50 bytes per triangle: the
// normal and three vertices as little-endian float32, and a 16-bit attribute.
std::vector<Vector3> ParseBinaryStl(std::string_view bytes, std::uint32_t triangles, const std::string& source) {
  VertexSet vertices;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + 84;
  for (std::uint32_t t = 0; t < triangles; ++t, data += 50) {
    for (int v = 1; v <= 3; ++v) {
      std::array<double, 3> p{};
      for (int i = 0; i < 3; ++i) {
        p[i] = BitCast<float>(LittleEndian32(data + 12 * v + 4 * i));
        CFID_THROW_UNLESS(std::isfinite(p[i]), source + ": triangle " + std::to_string(t) + " vertex " +
                                                   std::to_string(v) + ": not a finite number");
      }
      vertices.Add(p[0], p[1], p[2]);
    }
  }
  return std::move(vertices).Take(source);
}

// ASCII STL: solid NAME, then facets (facet normal N N N / outer loop / vertex X Y Z three times /
// endloop / endfacet), then endsolid; several solids may follow one another.
std::vector<Vector3> ParseAsciiStl(std::string_view text, const std::string& source) {
  TextReader reader(text, /*hash_comments=*/false, source);
  Words& words = reader.words();
  VertexSet vertices;
  reader.Expect("solid");
  words.SkipRestOfLine();
  for (;;) {
    const std::string_view word = words.Next();
    if (word == "endsolid") {
      words.SkipRestOfLine();
      const std::string_view next = words.Next();
      if (next.empty()) break;
      if (next != "solid") reader.Fail("expected 'solid' or the end of the file, found " + Quoted(next));
      words.SkipRestOfLine();
      continue;
    }
    if (word != "facet") {
      reader.Fail("expected 'facet' or 'endsolid', found " + reader.Found(word));
    }
    reader.Expect("normal");
    for (int i = 0; i < 3; ++i) (void)reader.Number(words.NextOnLine(), "facet normal");
    reader.Expect("outer");
    reader.Expect("loop");
    for (int v = 0; v < 3; ++v) {
      reader.Expect("vertex");
      reader.Point(vertices, "vertex");
    }
    reader.Expect("endloop");
    reader.Expect("endfacet");
  }
  return std::move(vertices).Take(source);
}

std::vector<Vector3> ParseStl(std::string_view bytes, const std::string& source) {
  // Binary files may begin with "solid" too, so the size, which a binary STL states, decides.
  if (bytes.size() >= 84) {
    const std::uint32_t triangles = LittleEndian32(reinterpret_cast<const unsigned char*>(bytes.data()) + 80);
    if (84 + 50 * std::uint64_t{triangles} == bytes.size()) return ParseBinaryStl(bytes, triangles, source);
  }
  Words first(bytes, /*hash_comments=*/false);
  if (first.Next() == "solid") return ParseAsciiStl(bytes, source);
  std::string binary = bytes.size() >= 84 ? "; as binary STL it states " +
                                                std::to_string(LittleEndian32(reinterpret_cast<const unsigned char*>(
                                                    bytes.data()) + 80)) + " triangles (84 + 50 bytes each)"
                                          : "";
  throw Error(source + ": neither an ASCII STL (which begins with 'solid') nor a binary STL of its size (" +
              std::to_string(bytes.size()) + " bytes" + binary + ")");
}

// PLY (Greg Turk's format): a header of elements and their properties, then the elements in
// order, as text or binary. Only the `vertex` element is read; the elements before it are skipped.
struct PlyProperty {
  std::string name;
  int size = 0;  // bytes of a value in a binary body
  char kind = 'f';  // 'i' signed, 'u' unsigned, 'f' floating
  bool list = false;
  int count_size = 0;  // bytes of a list's count
  char count_kind = 'u';
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

// Size and kind of a PLY scalar type, or nullopt.
std::optional<std::pair<int, char>> PlyType(std::string_view type) {
  static constexpr std::array<std::tuple<std::string_view, int, char>, 16> kTypes{{
      {"char", 1, 'i'}, {"int8", 1, 'i'}, {"uchar", 1, 'u'}, {"uint8", 1, 'u'},
      {"short", 2, 'i'}, {"int16", 2, 'i'}, {"ushort", 2, 'u'}, {"uint16", 2, 'u'},
      {"int", 4, 'i'}, {"int32", 4, 'i'}, {"uint", 4, 'u'}, {"uint32", 4, 'u'},
      {"float", 4, 'f'}, {"float32", 4, 'f'}, {"double", 8, 'f'}, {"float64", 8, 'f'},
  }};
  for (const auto& [name, size, kind] : kTypes) {
    if (name == type) return std::pair{size, kind};
  }
  return std::nullopt;
}

// The values of a binary PLY body, read in order.
class PlyBinary {
 public:
  PlyBinary(std::string_view body, bool big_endian, const std::string& source)
      : body_(body), big_endian_(big_endian), source_(source) {}

  double Value(int size, char kind) {
    if (body_.size() - position_ < static_cast<std::size_t>(size)) {
      throw Error(source_ + ": the body ends inside an element (" + std::to_string(body_.size()) + " bytes)");
    }
    const auto* bytes = reinterpret_cast<const unsigned char*>(body_.data()) + position_;
    position_ += size;
    std::uint64_t bits = 0;  // most significant byte first
    for (int i = 0; i < size; ++i) bits = bits << 8 | bytes[big_endian_ ? i : size - 1 - i];
    if (kind == 'f') return size == 4 ? BitCast<float>(static_cast<std::uint32_t>(bits)) : BitCast<double>(bits);
    if (kind == 'u') return static_cast<double>(bits);
    const int shift = 64 - 8 * size;  // sign-extends the value's top bit
    return static_cast<double>(static_cast<std::int64_t>(bits << shift) >> shift);
  }

  [[nodiscard]] std::size_t Remaining() const { return body_.size() - position_; }

 private:
  std::string_view body_;
  bool big_endian_;
  const std::string& source_;
  std::size_t position_ = 0;
};

std::vector<Vector3> ParsePly(std::string_view bytes, const std::string& source) {
  TextReader reader(bytes, /*hash_comments=*/false, source);
  Words& words = reader.words();
  reader.Expect("ply");
  reader.Expect("format");
  const std::string_view format = words.NextOnLine();
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
    reader.Fail("format: expected ascii, binary_little_endian or binary_big_endian, found " + reader.Found(format));
  }
  words.SkipRestOfLine();
  std::vector<PlyElement> elements;
  for (;;) {
    const std::string_view word = words.Next();
    if (word == "end_header") break;
    if (word == "comment" || word == "obj_info") {
      words.SkipRestOfLine();
    } else if (word == "element") {
      const std::string_view name = words.NextOnLine();
      if (name.empty()) reader.Fail("element: expected a name");
      elements.push_back({std::string(name), reader.Count(words.NextOnLine(), "element count"), {}});
    } else if (word == "property") {
      if (elements.empty()) reader.Fail("a property before any element");
      PlyProperty property;
      std::string_view type = words.NextOnLine();
      if (type == "list") {
        const auto count_type = PlyType(words.NextOnLine());
        if (!count_type || count_type->second == 'f') reader.Fail("property list: expected an integer count type");
        property.list = true;
        std::tie(property.count_size, property.count_kind) = *count_type;
        type = words.NextOnLine();
      }
      const auto scalar = PlyType(type);
      if (!scalar) reader.Fail("property: unknown type " + reader.Found(type));
      std::tie(property.size, property.kind) = *scalar;
      property.name = words.NextOnLine();
      if (property.name.empty()) reader.Fail("property: expected a name");
      elements.back().properties.push_back(std::move(property));
    } else {
      reader.Fail("expected a header line (element, property, comment or end_header), found " +
                  reader.Found(word));
    }
    if (!words.NextOnLine().empty()) reader.Fail("more words than the header line takes");
  }
  const auto vertex_element =
      std::find_if(elements.begin(), elements.end(), [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex_element == elements.end()) throw Error(source + ": the header declares no vertex element");
  std::array<int, 3> xyz{-1, -1, -1};
  for (std::size_t i = 0; i < vertex_element->properties.size(); ++i) {
    const PlyProperty& p = vertex_element->properties[i];
    for (int axis = 0; axis < 3; ++axis) {
      if (p.name == std::string(1, static_cast<char>('x' + axis))) {
        if (p.list) throw Error(source + ": vertex property " + p.name + " is a list");
        xyz[axis] = static_cast<int>(i);
      }
    }
  }
  if (*std::min_element(xyz.begin(), xyz.end()) < 0) throw Error(source + ": the vertex element lacks x, y or z");

  const bool ascii = format == "ascii";
  std::optional<PlyBinary> body;
  if (!ascii) body.emplace(bytes.substr(words.StartOfNextLine()), format == "binary_big_endian", source);
  const auto value = [&](int size, char kind, const PlyElement& e) {
    return ascii ? reader.Number(words.Next(), e.name.c_str()) : body->Value(size, kind);
  };
  VertexSet vertices;
  for (auto e = elements.begin(); e != std::next(vertex_element); ++e) {
    if (e->properties.empty()) continue;
    // A binary element takes at least a byte: a count beyond the body is refused before the
    // loop (a text element takes at least a word, and the loop stops at the end of the file).
    CFID_THROW_UNLESS(ascii || e->count <= body->Remaining(),
                      source + ": element " + e->name + ": " + std::to_string(e->count) +
                          " declared, more than the body's " + std::to_string(body->Remaining()) + " bytes hold");
    for (std::uint64_t k = 0; k < e->count; ++k) {
      std::array<double, 3> point{};
      for (std::size_t i = 0; i < e->properties.size(); ++i) {
        const PlyProperty& p = e->properties[i];
        if (!p.list) {
          const double v = value(p.size, p.kind, *e);
          for (int axis = 0; axis < 3; ++axis) {
            if (e == vertex_element && xyz[axis] == static_cast<int>(i)) point[axis] = v;
          }
          continue;
        }
        const double n = ascii ? static_cast<double>(reader.Count(words.Next(), "list count"))
                               : body->Value(p.count_size, p.count_kind);
        CFID_THROW_UNLESS(n >= 0, source + ": element " + e->name + " " + std::to_string(k) + ": list " + p.name +
                                      " has a negative count");
        for (double j = 0; j < n; ++j) (void)value(p.size, p.kind, *e);
      }
      if (e != vertex_element) continue;
      for (int axis = 0; axis < 3; ++axis) {
        CFID_THROW_UNLESS(std::isfinite(point[axis]), source + ": vertex " + std::to_string(k) + ": " +
                                                          static_cast<char>('x' + axis) + " is not a finite number");
      }
      vertices.Add(point[0], point[1], point[2]);
    }
  }
  return std::move(vertices).Take(source);
}

// OFF: the keyword (OFF, COFF, NOFF or CNOFF), the vertex, face and edge counts, then a line per
// vertex whose first three numbers are its position (colours and normals may follow).
std::vector<Vector3> ParseOff(std::string_view text, const std::string& source) {
  TextReader reader(text, /*hash_comments=*/true, source);
  Words& words = reader.words();
  const std::string_view keyword = words.Next();
  if (keyword != "OFF" && keyword != "COFF" && keyword != "NOFF" && keyword != "CNOFF") {
    reader.Fail("expected OFF, COFF, NOFF or CNOFF, found " + reader.Found(keyword));
  }
  std::string_view word = words.NextOnLine();
  if (word.empty()) word = words.Next();
  const std::uint64_t count = reader.Count(word, "vertex count");
  (void)reader.Count(words.NextOnLine(), "face count");
  words.SkipRestOfLine();  // the edge count, which readers ignore
  VertexSet vertices;
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::string_view x = words.Next();
    if (x.empty()) reader.Fail("the file ends after " + std::to_string(k) + " of " + std::to_string(count) + " vertices");
    const double px = reader.Number(x, "vertex");
    const double py = reader.Number(words.NextOnLine(), "vertex");
    const double pz = reader.Number(words.NextOnLine(), "vertex");
    vertices.Add(px, py, pz);
    words.SkipRestOfLine();
  }
  return std::move(vertices).Take(source);
}

}  // namespace

MeshFormat MeshFormatOf(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".obj") return MeshFormat::kObj;
  if (extension == ".stl") return MeshFormat::kStl;
  if (extension == ".ply") return MeshFormat::kPly;
  if (extension == ".off") return MeshFormat::kOff;
  throw Error(path + ": a mesh file's extension must be .obj, .stl, .ply or .off" +
              (extension.empty() ? std::string(" (it has none)") : ", not " + extension));
}

std::vector<Vector3> LoadMeshVertices(const std::string& path) {
  const MeshFormat format = MeshFormatOf(path);
  return ParseMeshVertices(ReadWholeFile(path, "mesh file"), format, path);
}

std::vector<Vector3> ParseMeshVertices(std::string_view bytes, MeshFormat format, const std::string& source) {
  switch (format) {
    case MeshFormat::kObj: return ParseObj(bytes, source);
    case MeshFormat::kStl: return ParseStl(bytes, source);
    case MeshFormat::kPly: return ParsePly(bytes, source);
    case MeshFormat::kOff: return ParseOff(bytes, source);
  }
  throw Error(source + ": unknown mesh format");
}

}  // namespace cfid::internal
