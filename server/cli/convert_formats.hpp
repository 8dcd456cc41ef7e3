#pragma once
// File conversion between the field's formats, callable from any subcommand (`emalive convert`
// uses it; `emalive solve` can reuse the format names and the writers). Amplitude -> position
// conversion needs the solver and is not done here: convertFile throws UsageError naming
// `emalive solve`.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "protocol/formats/pos_stream.hpp"
#include "protocol/formats/sweep_header.hpp"

namespace emalive::cli {

// A format to write: the file format plus the writer variant (EST ASCII / byte order, BVH single
// root). Names: ag500-amp ag50x-amp ag500-pos ag50x-pos txt est est-ascii est-be bvh bvh-single.
struct TargetFormat {
  protocol::SweepFormat format = protocol::SweepFormat::Auto;
  protocol::PosWriteOptions pos;
  std::string name;
};

TargetFormat parseTargetFormat(const std::string& name);       // throws UsageError
protocol::SweepFormat parseSourceFormat(const std::string& name);  // throws UsageError
// Sensible default for writing `out_path` (by extension) from a file whose header is `in`:
// .amp keeps the input's amp variant; .pos gives ag500-pos for 12-channel AG500 input, else
// ag50x-pos (it keeps rate and provenance); .txt txt; .ema/.est est; .bvh bvh.
TargetFormat defaultTarget(const std::string& out_path, const protocol::SweepHeader& in);

// "1-8,10" -> {0..7, 9} (1-based in, 0-based out); throws UsageError on bad text or channels
// outside 1..max.
std::vector<int> parseChannelList(const std::string& text, int max_channel);
std::vector<std::string> parseNameList(const std::string& text);

struct ConvertOptions {
  protocol::SweepFormat from = protocol::SweepFormat::Auto;
  std::string to;             // target format name; empty = by extension
  double rate_hz = 0;         // for inputs without a rate (AG500, .txt); 0 = default
  std::string channels;       // subset, e.g. "1-8"; empty = all
  std::string names;          // sensor names "T1,T2,..." for the output (EST, BVH, ...)
  bool allow_non_finite_amp = false;
  int txt_decimals = 2;
};

// Streams IN into OUT frame by frame. Returns the number of samples written.
// Throws UsageError (bad options, amp->pos), protocol::FormatError (bad data).
std::uint64_t convertFile(const std::string& in, const std::string& out, const ConvertOptions& options);

// Hook for amplitude -> position conversion: `emalive solve` registers its solver here (e.g. in
// addSolveCommand) and `emalive convert IN.amp OUT.pos` then calls it instead of failing with a
// usage error. Arguments: input path, output path, the options, and the resolved target format.
using AmpToPosConverter = std::function<std::uint64_t(const std::string& in, const std::string& out,
                                                      const ConvertOptions& options, const TargetFormat& target)>;
void setAmpToPosConverter(AmpToPosConverter converter);

// The header of OUT for IN's header, the channel subset and names (exposed for reuse).
protocol::SweepHeader outputHeader(const protocol::SweepHeader& in, const TargetFormat& target,
                                   const std::vector<int>& channels, const std::vector<std::string>& names);

}  // namespace emalive::cli
