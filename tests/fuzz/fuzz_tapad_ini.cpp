// Fuzz target: the [tapad] section parser of a Carstens/TAPADM ag500.ini
// (protocol/calibration/tapad_ini). Any input either parses into positive finite factors and
// +1/-1 polarities or throws FormatError; nothing else may escape, crash or hang.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "protocol/calibration/tapad_ini.hpp"
#include "protocol/format_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const emalive::protocol::TapadCalibration c = emalive::protocol::parseTapadIni(text, "fuzz.ini");
    for (int i = 0; i < 6; ++i) {
      if (!(std::isfinite(c.factors[i]) && c.factors[i] > 0)) std::abort();
      if (c.polarity[i] != 1 && c.polarity[i] != -1) std::abort();
    }
  } catch (const emalive::protocol::FormatError&) {
  }
  return 0;
}
