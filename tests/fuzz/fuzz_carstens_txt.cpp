// libFuzzer target: the carstens txt reader on arbitrary bytes (see fuzz_formats_common.hpp).
#include "tests/fuzz/fuzz_formats_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emalive;
  static const fuzz::TempInput input(".txt");
  const std::string& path = input.path();
  if (!fuzz::writeInput(path, data, size)) return 0;
  fuzz::readPos(path, protocol::SweepFormat::CarstensTxt);
  return 0;
}
