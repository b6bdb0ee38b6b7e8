// Fuzz target: a CSV file as identify --input FILE and evaluate read it: the same bytes as a
// readings file (LoadReadingsCsv) and as a truth file (LoadTruthCsv).

#include <sstream>

#include "evaluation/parsers.hpp"
#include "fuzz_support.hpp"
#include "io/parsers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cfid::fuzz::Bytes(data, size);
  try {
    std::istringstream in(bytes);
    (void)cfid::internal::ReadReadingsCsv(in, "readings.csv");
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  try {
    std::istringstream in(bytes);
    (void)cfid::internal::ReadTruthCsv(in, "truth.csv");
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  return 0;
}
