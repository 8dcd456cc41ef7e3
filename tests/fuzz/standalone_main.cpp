// Replays every file of the given folders (or files) through LLVMFuzzerTestOneInput once, so the
// fuzz corpora, and the reproducers of fixed crashes in them, run as regression tests in every
// build, not only in the clang fuzzing one.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

static void runFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

int main(int argc, char** argv) {
  std::size_t count = 0;
  for (int i = 1; i < argc; ++i) {
    std::filesystem::path arg = argv[i];
    if (std::filesystem::is_directory(arg)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(arg))
        if (e.is_regular_file()) runFile(e.path()), ++count;
    } else if (std::filesystem::is_regular_file(arg)) {
      runFile(arg), ++count;
    }
  }
  // Always try the empty input too.
  LLVMFuzzerTestOneInput(nullptr, 0);
  std::cout << "replayed " << count << " corpus inputs\n";
  return 0;
}
