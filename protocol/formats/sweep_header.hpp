#pragma once
// SweepHeader: what a reader learned about a recording besides its samples, and what a writer
// needs to write one. One struct for every format so the command line can stream any format into
// any other; fields a format cannot hold are ignored by its writer (documented in docs/formats.md).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace emalive::protocol {

enum class SweepFormat { Auto, Ag500Amp, Ag500Pos, Ag50xAmp, Ag50xPos, CarstensTxt, EstTrack, Bvh };

// The sample rates a file may state (docs/formats.md). EMA devices sample at 100-1250 Hz and
// animations at a few to a few hundred frames a second; a rate outside 0.1 Hz .. 100 kHz is a
// damaged header (the probe's SamplingFrequencyHz=1e-308 gave an infinite duration and a BVH
// Frame Time of 1e+308), refused with an error naming the file and the value.
inline constexpr double kMinSampleRateHz = 0.1;
inline constexpr double kMaxSampleRateHz = 100000.0;
inline bool saneSampleRate(double rate_hz) { return rate_hz >= kMinSampleRateHz && rate_hz <= kMaxSampleRateHz; }

struct SweepHeader {
  SweepFormat format = SweepFormat::Auto;
  int channels = 12;
  int transmitters = 6;  // amplitude files only; 0 for position files
  double rate_hz = 200;
  // Header keys in file order (AG50x key=value lines incl. Calf_Channel_k, EST header lines,
  // ...). Empty for headerless formats.
  std::vector<std::pair<std::string, std::string>> keys;
  std::vector<std::string> channel_names;  // sensor names; may be empty
  std::optional<std::uint64_t> samples;    // known in advance (binary files, EST, BVH)
  std::vector<std::vector<float>> calibration;  // AG50x amp Calf_Channel_k, may be empty
  int version = 3;                              // AG50x header version (V001..V003)
  // AG50x: header size stated in the file; 0 lets the writer choose the minimal size
  // (content + one NUL, as Carstens' software does). Kept so a rewrite is byte-identical.
  std::uint32_t header_bytes = 0;
};

// Short names used on the command line and by `emalive info`: ag500-amp, ag500-pos, ag50x-amp,
// ag50x-pos, txt, est, bvh ("auto" for Auto).
const char* formatName(SweepFormat format);
bool isAmplitudeFormat(SweepFormat format);
// Value of a key (first match), or nullptr.
const std::string* findKey(const SweepHeader& header, const std::string& key);
// Inserts or replaces a key, keeping its position when it exists.
void setKey(SweepHeader& header, const std::string& key, const std::string& value);

}  // namespace emalive::protocol
