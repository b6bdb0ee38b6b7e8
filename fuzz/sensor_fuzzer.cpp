// Fuzz target: a sensor file (cfid-sensor/1), parsed from bytes as LoadSensorModel parses a file,
// then its noise covariance, which the specific method and simulate derive from it.

#include "fuzz_support.hpp"
#include "io/parsers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const cfid::SensorModel sensor = cfid::internal::ParseSensorModel(cfid::fuzz::Bytes(data, size), "sensor.json");
    (void)cfid::NoiseCovariance(sensor);
  } catch (const cfid::Error& e) {
    cfid::fuzz::CheckRefusal(e);
  }
  return 0;
}
