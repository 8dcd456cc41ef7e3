// make_stream_fixtures OUT_DIR: writes the stream fixtures (server-side encoders' messages and
// manifest.json) for the viewer's decoder tests. Run by ctest into
// <build>/tests/fixtures/stream/; web-client/test/stream_fixtures.test.js reads them.
#include <cstdio>
#include <exception>

#include "tests/protocol/stream_fixtures/fixture_writer.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_stream_fixtures OUT_DIR\n");
    return 2;
  }
  try {
    emalive::fixtures::FixtureWriter w(argv[1]);
    emalive::fixtures::addCoilsCases(w);
    emalive::fixtures::addMeshCases(w);
    emalive::fixtures::addBvhCases(w);
    emalive::fixtures::addServerMessageCases(w);
    const std::size_t n = w.finish();
    std::printf("stream fixtures: %zu cases in %s\n", n, argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_stream_fixtures: %s\n", e.what());
    return 1;
  }
  return 0;
}
