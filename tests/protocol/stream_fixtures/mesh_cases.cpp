// Mesh fixtures (binary kind 2) from protocol::MeshEncoder, one encoder per case as the hub keeps
// one per client: a float32 keyframe; an int16 sequence with keyframes, deltas after them, a
// vertex leaving the bounds (forces a keyframe), vertices exactly on the bounds (q = ±32767) and
// a forced keyframe (a frame skipped for the client); an int16 keyframe with a NaN vertex.
// Expected vertices are the C++ MeshDecoder's output.
#include <cmath>
#include <limits>
#include <vector>

#include "protocol/messages/mesh_encoder.hpp"
#include "tests/protocol/stream_fixtures/fixture_writer.hpp"

namespace emalive::fixtures {
namespace {

using protocol::MeshFrame;
using nlohmann::json;

constexpr std::size_t kVertices = 40;

MeshFrame frameAt(int k) {
  MeshFrame m;
  for (std::size_t i = 0; i < kVertices; ++i) {
    const double di = double(i);
    m.tongue_xyz.push_back(float(-60.0 + 1.5 * di + 0.8 * std::sin(0.3 * k + di)));
    m.tongue_xyz.push_back(float(10.0 * std::cos(0.7 * di)));
    m.tongue_xyz.push_back(float(-20.0 + 8.0 * std::sin(0.2 * di) + 1.2 * std::cos(0.5 * k + 0.1 * di)));
  }
  const double a = 0.1 + 0.02 * k, c = std::cos(a), s = std::sin(a);
  m.jaw_T = {float(c), 0, float(s), float(-82 * (1 - c) - 4 * s),
             0, 1, 0, 0,
             float(-s), 0, float(c), float(4 * (1 - c) + 82 * s)};
  return m;
}

protocol::FrameTimes timesFor(std::uint64_t seq) {
  protocol::FrameTimes t;
  t.seq = seq;
  t.t_device_s = double(seq) * 0.005;
  t.t_received_s = 1765640000.0 + double(seq) * 0.005;
  t.t_processed_s = t.t_received_s + 0.0004;
  t.t_sent_s = t.t_received_s + 0.0006;
  return t;
}

json floats(const std::vector<float>& v) {
  json a = json::array();
  for (float x : v) a.push_back(numberOrNull(x));
  return a;
}
template <std::size_t N>
json floats(const std::array<float, N>& v) {
  return floats(std::vector<float>(v.begin(), v.end()));
}

struct Sequence {
  explicit Sequence(std::string n) : name(std::move(n)) {}
  std::string name;
  json files = json::array(), expected = json::array();
  protocol::MeshDecoder decoder;

  void add(FixtureWriter& w, const std::string& bytes, const MeshFrame& input) {
    const auto d = decoder.decode(bytes);
    require(d.has_value(), name + ": the C++ decoder reads message " + std::to_string(files.size()));
    files.push_back(w.file(name + "_" + std::to_string(files.size()) + ".bin", bytes));
    json e = timesJson(d->times);
    e["flags"] = d->flags;
    e["vertex_count"] = d->tongue_xyz.size() / 3;
    e["jaw"] = floats(d->jaw_T);
    e["bounds"] = floats(d->bounds);
    e["positions"] = floats(d->tongue_xyz);
    e["original_positions"] = floats(input.tongue_xyz);
    expected.push_back(e);
  }
  std::uint16_t flags(std::size_t k) const { return expected.at(k).at("flags").get<std::uint16_t>(); }
};

void finish(FixtureWriter& w, Sequence& s, double tolerance_mm) {
  w.addCase({{"name", s.name}, {"type", "mesh"}, {"files", s.files}, {"tolerance_mm", tolerance_mm},
             {"expected", s.expected}});
}

}  // namespace

void addMeshCases(FixtureWriter& w) {
  {
    Sequence s{"mesh_float32"};
    protocol::MeshEncoder enc(protocol::MeshEncoding::Float32);
    for (int k = 0; k < 2; ++k) {
      const MeshFrame m = frameAt(k);
      s.add(w, enc.encode(timesFor(500 + k), m, k == 0), m);
    }
    finish(w, s, 0.0);
  }
  {
    Sequence s{"mesh_int16"};
    protocol::MeshEncoder enc(protocol::MeshEncoding::Int16, 4);
    int k = 0;
    auto next = [&](MeshFrame m, bool force = false) {
      s.add(w, enc.encode(timesFor(600 + 3 * k), m, force), m);
      ++k;
    };
    using protocol::kMeshFlagDelta;
    using protocol::kMeshFlagKeyframe;
    for (int i = 0; i < 5; ++i) next(frameAt(i), i == 0);  // key, delta ×3, key (interval 4)
    require(s.flags(1) & kMeshFlagDelta, "a delta after the first keyframe");
    require(s.flags(4) & kMeshFlagKeyframe, "a keyframe after keyframe_interval messages");
    // Vertices 0 and 1 move onto the current bounds (q = -32767 and +32767) in two steps, so
    // that both steps fit int16 deltas (one jump could not: such a delta becomes a keyframe).
    const auto b = s.expected.back().at("bounds");
    const MeshFrame prev = frameAt(4);
    MeshFrame half = frameAt(5), edge = frameAt(6);
    for (int a = 0; a < 3; ++a) {
      const float lo = b.at(a).get<float>(), hi = b.at(3 + a).get<float>();
      half.tongue_xyz[a] = 0.5f * (prev.tongue_xyz[a] + lo);
      half.tongue_xyz[3 + a] = 0.5f * (prev.tongue_xyz[3 + a] + hi);
      edge.tongue_xyz[a] = lo;
      edge.tongue_xyz[3 + a] = hi;
    }
    next(half);
    next(edge);
    require((s.flags(5) & kMeshFlagDelta) && (s.flags(6) & kMeshFlagDelta), "the steps onto the bounds are deltas");
    for (int a = 0; a < 3; ++a)
      require(s.expected.back().at("positions").at(a) == b.at(a), "vertex 0 decodes to the lower bound (q = -32767)");
    // Vertex 7 leaves the bounds: the encoder must send a keyframe with new bounds.
    MeshFrame out = frameAt(7);
    out.tongue_xyz[7 * 3] += 200.0f;
    next(out);
    require(s.flags(7) & kMeshFlagKeyframe, "a vertex outside the bounds forces a keyframe");
    MeshFrame stay = frameAt(8);  // vertex 7 stays out there: a small step, sent as a delta
    stay.tongue_xyz[7 * 3] += 200.0f;
    next(stay);
    next(frameAt(9), true);  // the hub skipped a frame for this client
    require(s.flags(8) & kMeshFlagDelta, "a delta after the out-of-bounds keyframe");
    require(s.flags(9) & kMeshFlagKeyframe, "force_keyframe gives a keyframe");
    finish(w, s, 1e-4);
  }
  {
    Sequence s{"mesh_int16_nan_vertex"};
    protocol::MeshEncoder enc(protocol::MeshEncoding::Int16, 30);
    MeshFrame m = frameAt(0);
    m.tongue_xyz[3 * 3 + 1] = std::numeric_limits<float>::quiet_NaN();  // sent as the box minimum
    s.add(w, enc.encode(timesFor(900), m, true), m);
    finish(w, s, 1e-4);
  }
}

}  // namespace emalive::fixtures
