#pragma once
// The `[tapad]` section of a Carstens/TAPADM per-channel `ag500.ini` (spec ag500.md §5):
//   calibration factors = c1 c2 c3 c4 c5 c6
//   transmitter polarity = ++-+-+
// `;` starts a comment; keys are case-insensitive; other sections and keys are ignored.
#include <array>
#include <string>

namespace emalive::protocol {

struct TapadCalibration {
  std::array<double, 6> factors{1, 1, 1, 1, 1, 1};  // per transmitter
  // Per-transmitter sign applied to the amplitude on top of the model's normalisation
  // (+1 everywhere = the model as specified). Our reading of TAPADM's "transmitter polarity".
  std::array<int, 6> polarity{1, 1, 1, 1, 1, 1};
  // The per-transmitter factor the model multiplies by: factor * polarity.
  std::array<double, 6> effectiveFactors() const;
};

// Parses ini text; `source` names the file in errors. Throws FormatError with the line number on
// a malformed [tapad] key (wrong count, non-numeric or non-positive factor, bad polarity chars).
TapadCalibration parseTapadIni(const std::string& text, const std::string& source);
// Reads and parses a file.
TapadCalibration readTapadIni(const std::string& path);

}  // namespace emalive::protocol
