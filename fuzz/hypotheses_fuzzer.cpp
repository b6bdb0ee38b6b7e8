// Fuzz target: a hypotheses file (cfid-hypotheses/1), parsed from bytes as LoadHypotheses parses
// a file, then each formation's span form, the first thing compile and identify make of it.

#include "cfid/model/cone.hpp"
#include "fuzz_support.hpp"
#include "io/parsers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    for (const cfid::ContactFormation& formation :
         cfid::internal::ParseHypotheses(cfid::fuzz::Bytes(data, size), "hypotheses.json")) {
      (void)cfid::MakeSpanForm(formation);
    }
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  return 0;
}
