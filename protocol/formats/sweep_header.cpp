#include "protocol/formats/sweep_header.hpp"

namespace emalive::protocol {

const char* formatName(SweepFormat format) {
  switch (format) {
    case SweepFormat::Auto: return "auto";
    case SweepFormat::Ag500Amp: return "ag500-amp";
    case SweepFormat::Ag500Pos: return "ag500-pos";
    case SweepFormat::Ag50xAmp: return "ag50x-amp";
    case SweepFormat::Ag50xPos: return "ag50x-pos";
    case SweepFormat::CarstensTxt: return "txt";
    case SweepFormat::EstTrack: return "est";
    case SweepFormat::Bvh: return "bvh";
  }
  return "unknown";
}

bool isAmplitudeFormat(SweepFormat format) {
  return format == SweepFormat::Ag500Amp || format == SweepFormat::Ag50xAmp;
}

const std::string* findKey(const SweepHeader& header, const std::string& key) {
  for (const auto& kv : header.keys)
    if (kv.first == key) return &kv.second;
  return nullptr;
}

void setKey(SweepHeader& header, const std::string& key, const std::string& value) {
  for (auto& kv : header.keys)
    if (kv.first == key) {
      kv.second = value;
      return;
    }
  header.keys.emplace_back(key, value);
}

}  // namespace emalive::protocol
