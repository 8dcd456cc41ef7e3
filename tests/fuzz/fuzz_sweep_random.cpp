// libFuzzer target: the random-access sweep reader behind replay (protocol/formats/
// sweep_random_reader) on arbitrary bytes. The input's first byte picks the format (the four
// sweep formats, or Auto by magic and extension) and the rest is the file; samples are read in
// the order replay's seek can ask for them: first, last, middle, then indices taken from the
// input. Only FormatError is an expected outcome.
#include <algorithm>
#include <vector>

#include "protocol/formats/sweep_random_reader.hpp"
#include "tests/fuzz/fuzz_formats_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emalive;
  using protocol::SweepFormat;
  if (size < 1) return 0;
  static const fuzz::TempInput amp(".amp"), pos(".pos");
  const SweepFormat formats[] = {SweepFormat::Auto, SweepFormat::Ag500Amp, SweepFormat::Ag500Pos, SweepFormat::Ag50xAmp,
                                 SweepFormat::Ag50xPos};
  const SweepFormat format = formats[data[0] % 5];
  const std::string& path = (data[0] / 5) % 2 ? pos.path() : amp.path();
  if (!fuzz::writeInput(path, data + 1, size - 1)) return 0;
  try {
    protocol::SweepRandomReader r(path, format);
    const std::uint64_t n = r.samples();
    std::vector<float> values(static_cast<std::size_t>(r.valuesPerSample()));
    if (n == 0) return 0;
    std::vector<std::uint64_t> order = {0, n - 1, n / 2};
    for (std::size_t i = 1; i + 1 < std::min<std::size_t>(size, 64); i += 2)
      order.push_back((std::uint64_t(data[i]) << 8 | data[i + 1]) % n);
    for (std::uint64_t k : order) r.read(k, values.data());
  } catch (const protocol::FormatError&) {
  }
  return 0;
}
