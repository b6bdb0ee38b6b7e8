// The compiled library file (SPEC §4): Save and Load round trip exactly; a corrupt, truncated,
// foreign, other-version or missing file, and every change of one byte and every truncation, is
// refused with a one-line cfid::Error naming it; Save is atomic, leaves no temporary files and
// removes those that killed saves left.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cfid/common/error.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "cfid/offline/library.hpp"
#include "offline/parsers.hpp"
#include "support/floating_failures.hpp"
#include "support/test_files.hpp"

namespace cfid {
namespace {

using testing::ListDir;
using testing::ReadTestFile;
using testing::TestDir;
using testing::TestPath;
using testing::ThrowsErrorWith;
using testing::WriteTestFile;

// Header layout (lib/offline/library.cpp): magic 0..7, version 8..11, flags 12..15, payload size 16..23,
// CRC-32 of the payload 24..27, reserved 28..31; the payload follows.
constexpr std::size_t kVersionOffset = 8;
constexpr std::size_t kFlagsOffset = 12;
constexpr std::size_t kChecksumOffset = 24;
constexpr std::size_t kReservedOffset = 28;
constexpr std::size_t kHeaderSize = 32;

Contact MakeContact(ContactType type, const Vector3& point, const Vector3& normal, double mu,
                    int sides) {
  Contact c;
  c.type = type;
  c.point = point;
  c.normal = normal;
  c.mu = mu;
  c.pyramid_sides = sides;
  return c;
}

// Small real hypotheses covering every contact field: a full-dimensional cone, a lower-
// dimensional one, a frictionless contact and a given tangent.
std::vector<ContactFormation> SmallHypotheses() {
  Contact tilted =
      MakeContact(ContactType::kA, Vector3(-1.25, 4.12, -5), Vector3(0.6, 0, 0.8), 0.2, 4);
  tilted.tangent = Vector3(0, 1, 0);
  return {
      ContactFormation(
          "edge-face",
          {MakeContact(ContactType::kB, Vector3(1.25, 4.12, -5), Vector3(0, 0, 1), 0.3, 8),
           MakeContact(ContactType::kB, Vector3(1.25, -4.12, -5), Vector3(0, 0, 1), 0.3, 8)}),
      ContactFormation("vertex-face", {MakeContact(ContactType::kB, Vector3(1.25, -4.12, -5),
                                                   Vector3(0, 0, 1), 0.3, 8)}),
      ContactFormation("mixed", {tilted, MakeContact(ContactType::kC, Vector3(0.5, 0.5, 1),
                                                     Vector3(0, -1, 0), 0.0, 8)}),
  };
}

const Library& SmallLibrary() {
  static const Library library = CompileLibrary(SmallHypotheses());
  return library;
}

// Saves SmallLibrary() in the test's folder and returns the file's bytes.
std::string SavedBytes() {
  const std::string path = TestPath("saved.cfidlib");
  SmallLibrary().Save(path);
  return ReadTestFile(path);
}

std::uint32_t Crc32(const std::string& bytes) {  // the zlib / IEEE 802.3 polynomial
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char byte : bytes) {
    crc ^= static_cast<std::uint8_t>(byte);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void PutU32(std::string& bytes, std::size_t offset, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[offset + i] = static_cast<char>(value >> (8 * i));
}

// Whether loading `bytes` from a file is refused with a message naming it and holding `parts`.
::testing::AssertionResult Refused(const std::string& bytes, std::vector<std::string> parts) {
  const std::string path = WriteTestFile("damaged.cfidlib", bytes);
  parts.push_back(path);
  return ThrowsErrorWith([&] { (void)Library::Load(path); }, parts);
}

void ExpectSameContact(const Contact& a, const Contact& b) {
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.point, b.point);
  EXPECT_EQ(a.normal, b.normal);
  EXPECT_EQ(a.mu, b.mu);
  EXPECT_EQ(a.pyramid_sides, b.pyramid_sides);
  ASSERT_EQ(a.tangent.has_value(), b.tangent.has_value());
  if (a.tangent) {
    EXPECT_EQ(*a.tangent, *b.tangent);
  }
}

TEST(LibraryTest, RoundTripIsExact) {
  const std::string path = TestPath("round-trip.cfidlib");
  SmallLibrary().Save(path);
  const Library loaded = Library::Load(path);
  ASSERT_EQ(loaded.size(), SmallLibrary().size());
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    const CompiledFormation& a = SmallLibrary().formations()[i];
    const CompiledFormation& b = loaded.formations()[i];
    SCOPED_TRACE(a.formation.name());
    EXPECT_EQ(b.formation.name(), a.formation.name());
    ASSERT_EQ(b.formation.contacts().size(), a.formation.contacts().size());
    for (std::size_t j = 0; j < a.formation.contacts().size(); ++j) {
      ExpectSameContact(b.formation.contacts()[j], a.formation.contacts()[j]);
    }
    EXPECT_EQ(b.arithmetic, a.arithmetic);
    // Bit for bit: the file stores the doubles themselves.
    EXPECT_EQ(b.span.generators, a.span.generators);
    EXPECT_EQ(b.face.inequalities(), a.face.inequalities());
    EXPECT_EQ(b.face.equalities(), a.face.equalities());
    EXPECT_EQ(b.face.dimension(), a.face.dimension());
  }
  // The fixture covers a full-dimensional cone and lower-dimensional ones.
  EXPECT_EQ(SmallLibrary().formations()[0].face.dimension(), 5);
  EXPECT_EQ(SmallLibrary().formations()[1].face.dimension(), 3);
}

TEST(LibraryTest, RoundTripKeepsFloatingArithmetic) {
  CompileOptions options;
  options.arithmetic = Arithmetic::kFloating;
  const Library library = CompileLibrary(SmallHypotheses(), options);
  const std::string path = TestPath("floating.cfidlib");
  library.Save(path);
  const Library loaded = Library::Load(path);
  ASSERT_EQ(loaded.size(), library.size());
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    EXPECT_EQ(loaded.formations()[i].arithmetic, Arithmetic::kFloating);
    EXPECT_EQ(loaded.formations()[i].face.inequalities(),
              library.formations()[i].face.inequalities());
  }
}

// A saved library gets the mode an ordinary create gives (0666 less the umask), not mkstemp's
// owner-only 0600, so that other users of the robot's computer can load it.
TEST(LibraryTest, SavedFileHasTheUmasksMode) {
  const mode_t previous = umask(027);
  const std::string path = TestPath("mode.cfidlib");
  std::remove(path.c_str());
  SmallLibrary().Save(path);
  umask(previous);
  struct stat info {};
  ASSERT_EQ(stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, static_cast<mode_t>(0640));
}

TEST(LibraryTest, SavedBytesAreDeterministic) {
  const std::string first = SavedBytes();
  const std::string second = SavedBytes();
  EXPECT_EQ(first, second);
}

TEST(LibraryTest, RejectsCorruptPayload) {
  std::string bytes = SavedBytes();
  ASSERT_GT(bytes.size(), kHeaderSize + 100);
  bytes[kHeaderSize + 100] = static_cast<char>(bytes[kHeaderSize + 100] ^ 0x10);
  EXPECT_TRUE(Refused(bytes, {"corrupt", "checksum"}));
}

TEST(LibraryTest, RejectsCorruptChecksum) {
  std::string bytes = SavedBytes();
  bytes[kChecksumOffset] = static_cast<char>(bytes[kChecksumOffset] ^ 0x01);
  EXPECT_TRUE(Refused(bytes, {"corrupt", "checksum"}));
}

TEST(LibraryTest, RejectsInconsistentPayloadWithValidChecksum) {
  // A damaged file can still carry a matching checksum: its content is validated too. The first
  // contact's type code sits after the dominant share (8), the count (4), the name (4 + 9), the
  // empty label (4), the arithmetic code (1) and the contact count (4).
  std::string bytes = SavedBytes();
  const std::size_t type_offset = kHeaderSize + 8 + 4 + 4 + std::string("edge-face").size() + 4 + 1 + 4;
  ASSERT_EQ(bytes[type_offset], static_cast<char>(ContactType::kB));
  bytes[type_offset] = 9;
  PutU32(bytes, kChecksumOffset, Crc32(bytes.substr(kHeaderSize)));
  EXPECT_TRUE(Refused(bytes, {"corrupt", "contact type"}));

  // A count far beyond the file: refused before any allocation.
  std::string counted = SavedBytes();
  PutU32(counted, kHeaderSize + 8, 0xFFFFFFF0u);
  PutU32(counted, kChecksumOffset, Crc32(counted.substr(kHeaderSize)));
  EXPECT_TRUE(Refused(counted, {"corrupt", "count"}));
}

TEST(LibraryTest, RejectsTruncatedFile) {
  const std::string bytes = SavedBytes();
  EXPECT_TRUE(Refused(bytes.substr(0, bytes.size() - 1), {"truncated"}));
  EXPECT_TRUE(Refused(bytes.substr(0, kHeaderSize + 10), {"truncated"}));
  EXPECT_TRUE(Refused(bytes.substr(0, kHeaderSize), {"truncated"}));
  EXPECT_TRUE(Refused(bytes.substr(0, 20), {"truncated", "header"}));
}

// The bytes of a small library file for the exhaustive damage tests: SmallHypotheses() but the
// formation of two pyramids, so that every field stays (a tangent, a frictionless contact,
// dominant-contact cones, nesting and neighbours) in a few kilobytes.
std::string TinyLibraryBytes() {
  const std::vector<ContactFormation> all = SmallHypotheses();
  const std::string path = TestPath("tiny.cfidlib");
  CompileLibrary({all[1], all[2]}).Save(path);
  return ReadTestFile(path);
}

TEST(LibraryTest, EveryTruncationIsRefused) {
  const std::string bytes = TinyLibraryBytes();
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    SCOPED_TRACE(size);
    ASSERT_TRUE(Refused(bytes.substr(0, size), {}));
  }
}

// Every byte of the file, header included, is checked: the payload by its CRC-32 (which catches
// every burst of up to 32 bits), the header's fields by what they must hold.
TEST(LibraryTest, EveryChangeOfOneByteIsRefused) {
  const std::string bytes = TinyLibraryBytes();
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    const int original = static_cast<unsigned char>(bytes[at]);
    for (const int changed : {original ^ 0x01, original ^ 0x80, original ^ 0xFF, 0x00}) {
      if (changed == original) continue;
      std::string damaged = bytes;
      damaged[at] = static_cast<char>(changed);
      SCOPED_TRACE("byte " + std::to_string(at) + " to " + std::to_string(changed));
      ASSERT_TRUE(Refused(damaged, {}));
    }
  }
}

TEST(LibraryTest, NonZeroReservedHeaderFieldsAreRefused) {
  for (const std::size_t field : {kFlagsOffset, kReservedOffset}) {
    std::string bytes = SavedBytes();
    PutU32(bytes, field, 1);
    EXPECT_TRUE(Refused(bytes, {"corrupt", "reserved"})) << field;
  }
}

TEST(LibraryTest, RejectsForeignFile) {
  EXPECT_TRUE(Refused(R"({ "format": "cfid-hypotheses/1", "hypotheses": [] })"
                      "\n",
                      {"not a cfid library", "magic"}));
  EXPECT_TRUE(Refused("CFID", {"not a cfid library", "magic"}));
}

TEST(LibraryTest, RejectsOtherFormatVersion) {
  std::string bytes = SavedBytes();
  PutU32(bytes, kVersionOffset, 5);
  EXPECT_TRUE(Refused(bytes, {"version 5", "not supported", "versions 4 and 3"}));
}

// The small library's nesting: vertex-face's corner is edge-face's second contact.
TEST(LibraryTest, NestingIsComputedAndRoundTrips) {
  const Nesting& nesting = SmallLibrary().nesting();
  ASSERT_EQ(nesting.size(), 3u);
  EXPECT_EQ(nesting.containers(1), std::vector<std::uint32_t>{0});
  EXPECT_TRUE(nesting.containers(0).empty());
  EXPECT_TRUE(nesting.containers(2).empty());
  EXPECT_EQ(nesting.nested(0), std::vector<std::uint32_t>{1});
  const std::string path = TestPath("nesting.cfidlib");
  SmallLibrary().Save(path);
  EXPECT_EQ(Library::Load(path).nesting(), nesting);
}

// Files of format versions 1 (before the nesting relation) and 2 (before the neighbour graph)
// are refused by their version, with what they lack and a request to recompile.
TEST(LibraryTest, RefusesOlderVersionsAskingForARecompile) {
  for (const auto& [version, lacking] : {std::pair<std::uint32_t, const char*>{1, "nesting"},
                                         std::pair<std::uint32_t, const char*>{2, "neighbour graph"}}) {
    std::string old = SavedBytes();
    PutU32(old, kVersionOffset, version);
    EXPECT_TRUE(Refused(old, {"version " + std::to_string(version), lacking, "recompile"}));
  }
}

// The neighbour section ends the payload: per formation a count and its neighbours. Edge-face's
// contacts hold vertex-face's; "mixed" shares none.
constexpr std::size_t kNeighbourBytes = (4 + 4) + (4 + 4) + 4;

TEST(LibraryTest, NeighboursAreComputedAndRoundTrip) {
  const NeighbourGraph& graph = SmallLibrary().neighbours();
  ASSERT_EQ(graph.size(), 3u);
  EXPECT_EQ(graph.neighbours(0), std::vector<std::uint32_t>{1});
  EXPECT_EQ(graph.neighbours(1), std::vector<std::uint32_t>{0});
  EXPECT_TRUE(graph.neighbours(2).empty());
  const std::string bytes = SavedBytes();
  EXPECT_EQ(bytes.substr(bytes.size() - kNeighbourBytes), std::string("\1\0\0\0\1\0\0\0\1\0\0\0\0\0\0\0\0\0\0\0", 20));
  EXPECT_EQ(Library::Load(TestPath("saved.cfidlib")).neighbours(), graph);
}

TEST(LibraryTest, RejectsADamagedNeighbourGraphWithValidChecksum) {
  const std::string bytes = SavedBytes();
  // Vertex-face's neighbour (the last 4 bytes but 4): out of range, itself, or one-sided.
  const std::size_t index_offset = bytes.size() - 8;
  for (const auto& [value, message] : {std::pair<std::uint32_t, const char*>{7, "out of range"},
                                       std::pair<std::uint32_t, const char*>{1, "its own index"},
                                       std::pair<std::uint32_t, const char*>{2, "undirected"}}) {
    std::string damaged = bytes;
    PutU32(damaged, index_offset, value);
    PutU32(damaged, kChecksumOffset, Crc32(damaged.substr(kHeaderSize)));
    EXPECT_TRUE(Refused(damaged, {"corrupt", "neighbour", message}));
  }
}

TEST(LibraryTest, RejectsADamagedNestingWithValidChecksum) {
  const std::string bytes = SavedBytes();
  // The second formation's container (before the neighbour section, the last 8 bytes but 4):
  // point it out of range, at itself.
  const std::size_t index_offset = bytes.size() - kNeighbourBytes - 8;
  for (const auto& [value, message] : {std::pair<std::uint32_t, const char*>{7, "beyond"},
                                       std::pair<std::uint32_t, const char*>{1, "itself"}}) {
    std::string damaged = bytes;
    PutU32(damaged, index_offset, value);
    PutU32(damaged, kChecksumOffset, Crc32(damaged.substr(kHeaderSize)));
    EXPECT_TRUE(Refused(damaged, {"corrupt", "nesting", message}));
  }
}

// The dominant share opens the payload; the Library's invariants refuse it outside (0, 1].
TEST(LibraryTest, RejectsADamagedDominantShareWithValidChecksum) {
  const auto with_share = [](double share) {
    std::string damaged = SavedBytes();
    std::memcpy(&damaged[kHeaderSize], &share, sizeof share);
    PutU32(damaged, kChecksumOffset, Crc32(damaged.substr(kHeaderSize)));
    return damaged;
  };
  for (const double share : {0.0, -0.05, 1.5}) {
    SCOPED_TRACE(share);
    EXPECT_TRUE(Refused(with_share(share), {"corrupt", "dominant share"}));
  }
  EXPECT_TRUE(Refused(with_share(std::numeric_limits<double>::quiet_NaN()), {"corrupt", "not finite"}));
}

// A formation of n >= 2 contacts has one dominant-contact cone per contact, one contact none.
TEST(LibraryTest, RefusesDominantConesThatDoNotMatchTheContacts) {
  std::vector<CompiledFormation> formations = SmallLibrary().formations();
  ASSERT_EQ(formations[0].dominant.size(), 2u);
  formations[0].dominant.pop_back();
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Library(formations, SmallLibrary().nesting(), SmallLibrary().neighbours(), SmallLibrary().dominant_share()); },
      {"edge-face", "1 dominant-contact cones", "2 contacts"}));
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Library(SmallLibrary().formations(), SmallLibrary().nesting(), SmallLibrary().neighbours(), 0.0); },
      {"dominant share", "(0, 1]"}));
  // A dominant-contact cone outside its formation's hull: here of dimension 0 (six equalities).
  std::vector<CompiledFormation> flat = SmallLibrary().formations();
  flat[0].dominant[1] = FaceForm(RowMatrix(0, 6), RowMatrix::Identity(6, 6));
  EXPECT_TRUE(ThrowsErrorWith(
      [&] { (void)Library(flat, SmallLibrary().nesting(), SmallLibrary().neighbours(), SmallLibrary().dominant_share()); },
      {"edge-face", "dominant-contact cone of dimension 0", "dimension 5"}));
}

// The library fuzzer's finding (fuzz/corpus/library/generator-not-its-contacts): a file with a
// valid checksum whose generator held 3.8e307 loaded, and the specific method's solid angle of
// that cone came out 0, an internal error. The loader now computes the generators again from the
// contacts; a file whose generators are not those is refused.
TEST(LibraryTest, RefusesGeneratorsThatAreNotTheContactsPyramids) {
  for (const double factor : {1e300, 1 + 1e-6}) {
    std::vector<CompiledFormation> formations = SmallLibrary().formations();
    formations[1].span.generators(3, 2) *= factor;
    const Library doctored(formations, SmallLibrary().nesting(), SmallLibrary().neighbours(),
                           SmallLibrary().dominant_share());
    const std::string path = TestPath("doctored.cfidlib");
    doctored.Save(path);
    EXPECT_TRUE(ThrowsErrorWith([&] { (void)Library::Load(path); },
                                {path, formations[1].formation.name(), "not its contacts' friction pyramids"}))
        << "factor " << factor;
  }
  // Rounding far below the tolerance (a last-bit difference of another machine's cos and sin)
  // is not corruption.
  std::vector<CompiledFormation> formations = SmallLibrary().formations();
  formations[1].span.generators(3, 2) *= 1 + 1e-15;
  const std::string path = TestPath("rounded.cfidlib");
  Library(formations, SmallLibrary().nesting(), SmallLibrary().neighbours(), SmallLibrary().dominant_share()).Save(path);
  EXPECT_EQ(Library::Load(path).size(), SmallLibrary().size());
}

TEST(LibraryTest, LabelsRoundTrip) {
  std::vector<CompiledFormation> formations = SmallLibrary().formations();
  formations[0].formation = ContactFormation(formations[0].formation.name(), formations[0].formation.contacts(),
                                             std::nullopt, "table(2) @o0");
  const std::string path = TestPath("labelled.cfidlib");
  Library(formations, SmallLibrary().nesting(), SmallLibrary().neighbours(), SmallLibrary().dominant_share()).Save(path);
  const Library loaded = Library::Load(path);
  EXPECT_EQ(loaded.formations()[0].formation.label(), "table(2) @o0");
  EXPECT_EQ(loaded.formations()[1].formation.label(), "");
}

// Version 3 is version 4 without the labels, and is still read: the library fuzzer's seed of the
// paper's nine formations, written by the version before labels (fuzz/corpus/library, after its
// steering byte 0: as is).
TEST(LibraryTest, ReadsVersion3WithoutLabels) {
  const std::string seed = ReadTestFile(std::string(CFID_SOURCE_DIR) + "/fuzz/corpus/library/paper-nine-exact-as-is");
  ASSERT_EQ(seed[0], '\0');
  const std::string bytes = seed.substr(1);
  ASSERT_EQ(bytes[kVersionOffset], 3);
  const Library old = internal::ParseLibrary(bytes, "version-3.cfidlib");
  ASSERT_EQ(old.size(), 9u);
  const Library now = CompileLibrary(LoadHypotheses(std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json"));
  for (std::size_t i = 0; i < old.size(); ++i) {
    EXPECT_EQ(old.formations()[i].formation.name(), now.formations()[i].formation.name());
    EXPECT_EQ(old.formations()[i].formation.label(), "");
    // (Its rows in the double description's order, which the certificate has changed since.)
    EXPECT_EQ(old.formations()[i].face.inequalities().rows(), now.formations()[i].face.inequalities().rows());
    EXPECT_EQ(old.formations()[i].span.generators, now.formations()[i].span.generators);
  }
}

TEST(LibraryTest, RejectsMissingFile) {
  const std::string path = TestPath("no-such-library.cfidlib");
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Library::Load(path); }, {path, "cannot open"}));
}

TEST(LibraryTest, RejectsDirectory) {
  const std::string path = TestDir();
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)Library::Load(path); }, {path, "cannot read"}));
}

TEST(LibraryTest, RejectsTrailingBytes) {
  EXPECT_TRUE(Refused(SavedBytes() + std::string(1, '\0'), {"corrupt", "trailing bytes"}));
}

TEST(LibraryTest, RejectsEmptyFile) { EXPECT_TRUE(Refused("", {"empty"})); }

TEST(LibraryTest, FailedSaveThrowsAndLeavesNothing) {
  const std::string dir = TestPath("no-such-dir");
  const std::string path = dir + "/library.cfidlib";
  EXPECT_TRUE(ThrowsErrorWith([&] { SmallLibrary().Save(path); }, {path, "cannot"}));
  EXPECT_EQ(ListDir(TestDir()), std::vector<std::string>{});
}

TEST(LibraryTest, SaveOverADirectoryFailsAndLeavesNoTemporaryFile) {
  const std::string path = TestPath("a-directory");
  std::filesystem::create_directory(path);
  EXPECT_TRUE(ThrowsErrorWith([&] { SmallLibrary().Save(path); }, {path, "cannot write"}));
  EXPECT_EQ(ListDir(TestDir()), std::vector<std::string>{"a-directory"});
  EXPECT_EQ(ListDir(path), std::vector<std::string>{});
}

TEST(LibraryTest, SaveReplacesAnExistingFileWhole) {
  const std::string expected = SavedBytes();  // saved.cfidlib
  const std::string path = WriteTestFile("existing.cfidlib", std::string(3 * expected.size(), 'x'));
  SmallLibrary().Save(path);
  EXPECT_EQ(ReadTestFile(path), expected);  // no tail of the longer old file remains
  EXPECT_EQ(Library::Load(path).size(), SmallLibrary().size());
  EXPECT_EQ(ListDir(TestDir()), (std::vector<std::string>{"existing.cfidlib", "saved.cfidlib"}));
}

// The pid of a process that has ended (and been reaped), so no process has it for now.
pid_t EndedProcessId() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  waitpid(pid, nullptr, 0);
  return pid;
}

TEST(LibraryTest, SaveRemovesOnlyTheTemporariesOfEndedWrites) {
  const std::string path = WriteTestFile("lib.cfidlib", "an older library");
  const std::string prefix = "lib.cfidlib.tmp-";
  // A killed write's half-written temporary; one of a write still running here; one whose pid has
  // ended but that a live process (this one) holds locked, as a writer in another PID namespace
  // does; a name of another pattern; a temporary of another path.
  const std::string ended = prefix + std::to_string(EndedProcessId()) + "-AbC123";
  const std::string running = prefix + std::to_string(getpid()) + "-XyZ789";
  const std::string locked = prefix + std::to_string(EndedProcessId()) + "-LoCk00";
  const std::string other_pattern = prefix + "notapid";
  const std::string other_path = "other.cfidlib.tmp-" + std::to_string(EndedProcessId()) + "-AbC123";
  for (const std::string& name : {ended, running, locked, other_pattern, other_path}) {
    WriteTestFile(name, SavedBytes().substr(0, 40));
  }
  const int held = open(TestPath(locked).c_str(), O_RDONLY);
  ASSERT_GE(held, 0);
  ASSERT_EQ(flock(held, LOCK_EX), 0);
  SmallLibrary().Save(path);
  close(held);
  EXPECT_EQ(Library::Load(path).size(), SmallLibrary().size());
  std::vector<std::string> expected = {"lib.cfidlib", locked, other_pattern, running, other_path, "saved.cfidlib"};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(ListDir(TestDir()), expected);
}

TEST(LibraryTest, RejectsDuplicateNames) {
  const std::vector<ContactFormation> twice = {SmallHypotheses()[1], SmallHypotheses()[1]};
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)CompileLibrary(twice); }, {"duplicate", "vertex-face"}));
}

TEST(LibraryTest, ContactsWhoseGeneratorsWouldOverflowAreRefusedBeforeCompiling) {
  // A contact whose moment r x d or pyramid would overflow a double is not a valid contact: it is
  // refused when the formation is built, so it never reaches the exact conversion (where GMP
  // would abort on an infinite edge) or the library file.
  EXPECT_TRUE(ThrowsErrorWith(
      [] {
        (void)ContactFormation("far", {MakeContact(ContactType::kB, Vector3(1.7e308, -1.7e308, 1.7e308),
                                                   Vector3(0, 0, -1), 0.3, 8)});
      },
      {"contacts[0].point", "too far", "overflow"}));
  EXPECT_TRUE(ThrowsErrorWith(
      [] {
        (void)ContactFormation("slippery", {MakeContact(ContactType::kB, Vector3::Zero(),
                                                        Vector3(0, 0, 1), 1e300, 8)});
      },
      {"contacts[0].mu", "too large"}));
}

// The bundled paper example's nine formations.
std::vector<ContactFormation> PaperHypotheses() {
  return LoadHypotheses(std::string(CFID_SOURCE_DIR) + "/examples/paper/hypotheses.json");
}

// The 61 formations `cfid hypothesize examples/scenes/peg-in-hole.json` generates, in its order.
std::vector<ContactFormation> PegFormations() {
  std::vector<ContactFormation> formations;
  const Scene scene = LoadScene(std::string(CFID_SOURCE_DIR) + "/examples/scenes/peg-in-hole.json");
  for (const GeneratedFormation& g : Hypothesize(scene).formations) formations.push_back(g.formation);
  return formations;
}

// A generated set that compiles in about a second: the peg formations of at most four contacts
// at the second orientation (faces and edges on the floor or a wall), whose cones nest: two
// corners on the floor lie in those two on the floor and two on a wall.
std::vector<ContactFormation> SmallGeneratedSet() {
  std::vector<ContactFormation> set;
  for (const ContactFormation& f : PegFormations()) {
    const std::string& name = f.name();
    if (f.contacts().size() <= 4 && name.compare(name.size() - 3, 3, "@o1") == 0) set.push_back(f);
  }
  return set;
}

// The bytes of the library file of `hypotheses` compiled with `jobs` jobs.
std::string CompiledBytes(const std::vector<ContactFormation>& hypotheses, unsigned jobs,
                          Arithmetic arithmetic = Arithmetic::kExact) {
  CompileOptions options;
  options.jobs = jobs;
  options.arithmetic = arithmetic;
  const std::string path = TestPath("jobs-" + std::to_string(jobs) + ".cfidlib");
  CompileLibrary(hypotheses, options).Save(path);
  return ReadTestFile(path);
}

TEST(LibraryTest, CompileIsByteIdenticalForEveryJobCount) {
  for (const auto& [name, hypotheses] :
       {std::pair{"paper", PaperHypotheses()}, std::pair{"generated", SmallGeneratedSet()}}) {
    SCOPED_TRACE(name);
    const std::string serial = CompiledBytes(hypotheses, 1);
    // Both sets nest, so nesting columns decided by different workers are in the comparison.
    const Library library = Library::Load(TestPath("jobs-1.cfidlib"));
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < library.size(); ++i) pairs += library.nesting().containers(i).size();
    EXPECT_GT(pairs, 0u);
    EXPECT_EQ(CompiledBytes(hypotheses, 2), serial);
    EXPECT_EQ(CompiledBytes(hypotheses, 3), serial);
  }
}

TEST(LibraryTest, FloatingCompileIsByteIdenticalForEveryJobCount) {
  const std::string serial = CompiledBytes(PaperHypotheses(), 1, Arithmetic::kFloating);
  EXPECT_EQ(CompiledBytes(PaperHypotheses(), 2, Arithmetic::kFloating), serial);
}

TEST(LibraryTest, MoreJobsThanFormationsCompileTheSameLibrary) {
  EXPECT_EQ(CompiledBytes(SmallHypotheses(), 8), CompiledBytes(SmallHypotheses(), 1));
  EXPECT_EQ(CompiledBytes({SmallHypotheses()[0]}, 4), CompiledBytes({SmallHypotheses()[0]}, 1));
  CompileOptions three_jobs;
  three_jobs.jobs = 3;
  EXPECT_EQ(CompileLibrary({}, three_jobs).size(), 0u);
}

TEST(LibraryTest, ZeroJobsAreRefused) {
  CompileOptions options;
  options.jobs = 0;
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)CompileLibrary(SmallHypotheses(), options); }, {"jobs", "at least 1"}));
}

// The message of the cfid::Error that compiling `hypotheses` in floating point with `jobs` jobs
// throws.
std::string FloatingFailure(const std::vector<ContactFormation>& hypotheses, unsigned jobs) {
  CompileOptions options;
  options.arithmetic = Arithmetic::kFloating;
  options.jobs = jobs;
  try {
    (void)CompileLibrary(hypotheses, options);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "the compile with " << jobs << " jobs did not fail";
  return "";
}

// The floating conversion fails on the ring (formation 0 of FloatingFailureFormations) later
// than on the corners (1), so with two jobs the corners' failure arrives first, and the compile
// must still report the ring's, as a serial compile does.
TEST(LibraryTest, ParallelCompileReportsTheFirstFailingFormationInFileOrder) {
  const std::vector<ContactFormation> failing = testing::FloatingFailureFormations();
  const std::vector<ContactFormation> paper = PaperHypotheses();
  for (const std::vector<ContactFormation>& hypotheses :
       {std::vector<ContactFormation>{failing[0], failing[1], paper[0], paper[1]},
        std::vector<ContactFormation>{paper[0], failing[1], failing[0], paper[1], paper[2]}}) {
    const std::string serial = FloatingFailure(hypotheses, 1);
    const std::string& first = hypotheses[hypotheses[0].name() == failing[0].name() ? 0 : 1].name();
    EXPECT_NE(serial.find("hypothesis '" + first + "'"), std::string::npos) << serial;
    EXPECT_NE(serial.find("floating-point"), std::string::npos) << serial;
    EXPECT_EQ(FloatingFailure(hypotheses, 2), serial);
    EXPECT_EQ(FloatingFailure(hypotheses, 3), serial);
  }
}

// With several jobs the progress callback still runs on the calling thread, once per formation,
// counting up to the total.
TEST(LibraryTest, ParallelCompileReportsProgressOnTheCallingThread) {
  const std::vector<ContactFormation> hypotheses = PaperHypotheses();
  std::vector<std::size_t> done;
  std::set<std::string> names;
  bool other_thread = false;
  const std::thread::id caller = std::this_thread::get_id();
  CompileOptions options;
  options.jobs = 3;
  options.progress = [&](std::size_t count, std::size_t total, const std::string& name) {
    done.push_back(count);
    names.insert(name);
    other_thread = other_thread || std::this_thread::get_id() != caller || total != hypotheses.size();
  };
  (void)CompileLibrary(hypotheses, options);
  EXPECT_FALSE(other_thread);
  ASSERT_EQ(done.size(), hypotheses.size());
  for (std::size_t k = 0; k < done.size(); ++k) EXPECT_EQ(done[k], k + 1);
  EXPECT_EQ(names.size(), hypotheses.size());
}

// The pieces an MPI compile is made of: two shares (even and odd formations), their formations
// through the file's records, each share's nesting columns from the hypotheses and every cone's
// dimension alone, then AssembleLibrary, give the library CompileLibrary gives.
TEST(LibraryTest, SharesAssembleToTheCompiledLibrary) {
  const std::vector<ContactFormation> hypotheses = PaperHypotheses();
  FormationShare shares[2];
  for (std::size_t i = 0; i < hypotheses.size(); ++i) shares[i % 2].Compile(hypotheses[i], i, CompileOptions{});
  std::vector<std::vector<CompiledFormation>> received;
  for (const FormationShare& share : shares) {
    received.push_back(ParseFormations(SerializeFormations(share.formations()), "a share"));
  }
  std::vector<CompiledFormation> all;
  for (std::size_t i = 0; i < hypotheses.size(); ++i) all.push_back(received[i % 2][i / 2]);
  std::vector<int> dimensions;
  for (const CompiledFormation& f : all) dimensions.push_back(f.face.dimension());
  std::vector<std::vector<std::uint32_t>> nested_in(hypotheses.size());
  for (const FormationShare& share : shares) {
    EXPECT_TRUE(ThrowsErrorWith([&] { (void)share.NestedIn(hypotheses, {6, 6}); }, {"2 cone dimensions", "9 hypotheses"}));
    const std::vector<std::vector<std::uint32_t>> columns = share.NestedIn(hypotheses, dimensions);
    ASSERT_EQ(columns.size(), share.indices().size());
    for (std::size_t k = 0; k < columns.size(); ++k) nested_in[share.indices()[k]] = columns[k];
  }
  const std::string path = TestPath("assembled.cfidlib");
  AssembleLibrary(all, nested_in, kDefaultDominantShare).Save(path);
  EXPECT_EQ(ReadTestFile(path), CompiledBytes(hypotheses, 1));
}

TEST(LibraryTest, ParseFormationsRejectsDamagedBytes) {
  const std::string bytes = SerializeFormations(SmallLibrary().formations());
  EXPECT_EQ(ParseFormations(bytes, "here").size(), SmallLibrary().size());
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)ParseFormations(bytes.substr(0, bytes.size() - 1), "rank 1"); },
                              {"rank 1", "corrupt formation data"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)ParseFormations(bytes + "x", "rank 1"); }, {"rank 1", "trailing"}));
}

TEST(LibraryTest, AssembleLibraryRejectsBadNestingColumns) {
  const std::vector<CompiledFormation>& f = SmallLibrary().formations();
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)AssembleLibrary(f, {{}, {}}, kDefaultDominantShare); }, {"columns"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)AssembleLibrary(f, {{1}, {1}, {}}, kDefaultDominantShare); },
                              {"column of formation 1"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)AssembleLibrary(f, {{2, 1}, {}, {}}, kDefaultDominantShare); },
                              {"ascending"}));
  EXPECT_TRUE(ThrowsErrorWith([&] { (void)AssembleLibrary(f, {{7}, {}, {}}, kDefaultDominantShare); },
                              {"column of formation 0"}));
}

}  // namespace
}  // namespace cfid
