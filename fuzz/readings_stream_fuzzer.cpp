// Fuzz target: readings arriving on standard input, as `cfid identify LIBRARY --input -` reads
// them: the bytes come one line per read (as a sensor driver's pipe delivers them), each reading
// is checked and identified against the paper example's library before the next line is read.

#include <istream>
#include <optional>
#include <streambuf>

#include "paper_identifier.hpp"

namespace {

// Hands out its bytes one line per read, as a pipe does when the writer flushes each line.
class LineAtATime : public std::streambuf {
 public:
  explicit LineAtATime(std::string bytes) : bytes_(std::move(bytes)) {}

 protected:
  int_type underflow() override {
    if (next_ >= bytes_.size()) return traits_type::eof();
    const std::size_t newline = bytes_.find('\n', next_);
    const std::size_t end = newline == std::string::npos ? bytes_.size() : newline + 1;
    setg(bytes_.data() + next_, bytes_.data() + next_, bytes_.data() + end);
    next_ = end;
    return traits_type::to_int_type(*gptr());
  }

 private:
  std::string bytes_;
  std::size_t next_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const cfid::Identifier identifier(cfid::fuzz::PaperLibrary(), {}, cfid::fuzz::PaperSensor(),
                                           cfid::fuzz::QuickOptions());
  static cfid::Workspace workspace(identifier);
  LineAtATime lines(cfid::fuzz::Bytes(data, size));
  std::istream in(&lines);
  try {
    cfid::ReadingsCsvStream stream(in, "standard input");
    for (std::uint64_t i = 0;; ++i) {
      const std::optional<cfid::Wrench> reading = stream.Next();
      if (!reading.has_value()) break;
      identifier.CheckReading(*reading);
      (void)cfid::Identify(identifier, workspace, *reading, i);
    }
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  return 0;
}
