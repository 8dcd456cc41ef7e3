// BVH reader: any number of ROOTs, keywords and channel names in any case, then MOTION. Each node
// that has an End Site is a coil: its position is the node's world origin, its axis the world
// rotation applied to the (normalised) End Site offset, returned as phi/theta. rms and extra are
// 0 (BVH does not carry them). Translation of a node = OFFSET + its position channels.
#include <cmath>
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/bvh.hpp"
#include "protocol/formats/pos_source.hpp"
#include "protocol/formats/text_lines.hpp"
#include "protocol/math_constants.hpp"

namespace emalive::protocol::detail {

namespace {

constexpr int kMaxDepth = 64;
constexpr std::size_t kMaxTokens = 200000;  // a 24-coil hierarchy has ~800
constexpr double kDeg = kRadPerDeg;

struct Token {
  std::string text;
  std::uint64_t line;
};

struct Node {
  std::string name;
  int parent = -1;
  double offset[3] = {0, 0, 0};
  std::vector<int> channels;  // 0..2 position x y z, 3..5 rotation x y z
  int first_channel = 0;      // index into the motion line
  bool has_end = false;
  double end[3] = {0, 0, 0};
};

std::string upper(std::string s) {
  for (char& c : s)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return s;
}

class BvhPosSource : public PosSource {
 public:
  BvhPosSource(const std::string& path, const PosReadOptions& options) : file_(path), lines_(file_) {
    tokenizeHierarchy();
    parseHierarchy();
    readMotionHeader();
    if (options.rate_hz > 0) header_.rate_hz = options.rate_hz;
  }
  const SweepHeader& header() const override { return header_; }

  bool next(PosRecord* records) override {
    std::string line;
    std::vector<std::string_view> f;
    for (;;) {
      if (!lines_.next(line)) {
        if (read_ < frames_)
          throw FormatError::atLine(file_.path(), lines_.lineNumber() + 1,
                                    std::to_string(frames_) + " motion lines (Frames:)",
                                    "end of file after " + std::to_string(read_));
        return false;
      }
      splitFields(line, f);
      if (!f.empty()) break;
    }
    if (read_ >= frames_)
      throw FormatError::atLine(file_.path(), lines_.lineNumber(), "the end of the file after Frames: " + std::to_string(frames_) + " lines",
                                quoteForMessage(line));
    if (f.size() != static_cast<std::size_t>(total_channels_))
      throw FormatError::atLine(file_.path(), lines_.lineNumber(),
                                std::to_string(total_channels_) + " values (the CHANNELS of the hierarchy)",
                                std::to_string(f.size()) + " values");
    values_.resize(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (!parseDouble(f[i], values_[i]))
        throw FormatError::atLine(file_.path(), lines_.lineNumber(), "a number in column " + std::to_string(i + 1),
                                  quoteForMessage(f[i]));
      if (std::isinf(values_[i]))
        throw FormatError::atLine(file_.path(), lines_.lineNumber(), "a finite value or nan in column " + std::to_string(i + 1),
                                  "Inf");
    }
    evaluate(records);
    ++read_;
    return true;
  }

 private:
  [[noreturn]] void fail(std::uint64_t line, const std::string& expected, const std::string& found) {
    throw FormatError::atLine(file_.path(), line, expected, found);
  }

  void tokenizeHierarchy() {
    std::string line;
    std::vector<std::string_view> f;
    while (lines_.next(line)) {
      splitFields(line, f);
      if (!f.empty() && upper(std::string(f[0])) == "MOTION") {
        motion_line_ = lines_.lineNumber();
        return;
      }
      for (auto t : f) {
        tokens_.push_back({std::string(t), lines_.lineNumber()});
        if (tokens_.size() > kMaxTokens) fail(lines_.lineNumber(), "a hierarchy of at most 200000 tokens", "more");
      }
    }
    fail(lines_.lineNumber() + 1, "a MOTION line after the HIERARCHY", "end of file");
  }

  const Token& take(const char* what) {
    if (pos_ >= tokens_.size()) fail(motion_line_, what, "MOTION (hierarchy ended early)");
    return tokens_[pos_++];
  }

  double takeNumber(const char* what) {
    const Token& t = take(what);
    double v;
    if (!parseDouble(t.text, v) || !std::isfinite(v)) fail(t.line, what, quoteForMessage(t.text));
    return v;
  }

  void expect(const char* word) {
    const Token& t = take(word);
    if (upper(t.text) != word) fail(t.line, std::string("'") + word + "'", quoteForMessage(t.text));
  }

  void parseNode(int parent, int depth, std::uint64_t line) {
    if (depth > kMaxDepth) fail(line, "a hierarchy at most 64 levels deep", "deeper");
    Node n;
    n.parent = parent;
    // Name: tokens up to "{" joined with '_' (as Blender does).
    for (;;) {
      const Token& t = take("a joint name and '{'");
      if (t.text == "{") break;
      n.name += (n.name.empty() ? "" : "_") + t.text;
    }
    if (n.name.empty()) fail(line, "a joint name", "'{'");
    expect("OFFSET");
    for (double& o : n.offset) o = takeNumber("an OFFSET number");
    const Token& ch = take("CHANNELS");
    if (upper(ch.text) != "CHANNELS") fail(ch.line, "'CHANNELS'", quoteForMessage(ch.text));
    double count = takeNumber("a channel count");
    if (count < 0 || count > 6 || count != std::floor(count)) fail(ch.line, "0 to 6 channels", formatFloat(static_cast<float>(count)));
    for (int i = 0; i < static_cast<int>(count); ++i) {
      const Token& c = take("a channel name");
      std::string u = upper(c.text);
      static const char* kNames[6] = {"XPOSITION", "YPOSITION", "ZPOSITION", "XROTATION", "YROTATION", "ZROTATION"};
      int k = -1;
      for (int j = 0; j < 6; ++j)
        if (u == kNames[j]) k = j;
      if (k < 0) fail(c.line, "a channel name like Xposition or Zrotation", quoteForMessage(c.text));
      n.channels.push_back(k);
    }
    n.first_channel = total_channels_;
    total_channels_ += static_cast<int>(n.channels.size());
    int self = static_cast<int>(nodes_.size());
    nodes_.push_back(n);
    for (;;) {
      const Token& t = take("JOINT, End Site or '}'");
      std::string u = upper(t.text);
      if (u == "}") return;
      if (u == "JOINT") {
        parseNode(self, depth + 1, t.line);
      } else if (u == "END") {
        const Token& s = take("Site");
        if (upper(s.text) != "SITE") fail(s.line, "'Site'", quoteForMessage(s.text));
        expect("{");
        expect("OFFSET");
        double e[3];
        for (double& v : e) v = takeNumber("an End Site OFFSET number");
        expect("}");
        if (!nodes_[self].has_end) {
          nodes_[self].has_end = true;
          for (int i = 0; i < 3; ++i) nodes_[self].end[i] = e[i];
          if (std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) < 1e-9)
            fail(s.line, "an End Site OFFSET of nonzero length (the coil axis)", "0 0 0");
        }
      } else {
        fail(t.line, "JOINT, End Site or '}'", quoteForMessage(t.text));
      }
    }
  }

  void parseHierarchy() {
    if (tokens_.empty() || upper(tokens_[0].text) != "HIERARCHY")
      fail(tokens_.empty() ? 1 : tokens_[0].line, "'HIERARCHY'", tokens_.empty() ? "nothing" : quoteForMessage(tokens_[0].text));
    pos_ = 1;
    while (pos_ < tokens_.size()) {
      const Token& t = take("ROOT");
      if (upper(t.text) != "ROOT") fail(t.line, "'ROOT'", quoteForMessage(t.text));
      parseNode(-1, 0, t.line);
    }
    if (nodes_.empty()) fail(motion_line_, "at least one ROOT", "none");
    header_.format = SweepFormat::Bvh;
    header_.transmitters = 0;
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (nodes_[i].has_end) {
        coils_.push_back(static_cast<int>(i));
        header_.channel_names.push_back(nodes_[i].name);
      }
    if (coils_.empty()) fail(motion_line_, "at least one joint with an End Site (a coil)", "none");
    header_.channels = static_cast<int>(coils_.size());
    tokens_.clear();
    tokens_.shrink_to_fit();
  }

  void readMotionHeader() {
    std::string line;
    std::vector<std::string_view> f;
    auto nextNonEmpty = [&](const char* what) {
      do {
        if (!lines_.next(line)) fail(lines_.lineNumber() + 1, what, "end of file");
        splitFields(line, f);
      } while (f.empty());
    };
    nextNonEmpty("'Frames: N'");
    long long n;
    if (f.size() != 2 || upper(std::string(f[0])) != "FRAMES:" || !parseInt64(f[1], n) || n < 0)
      fail(lines_.lineNumber(), "'Frames: N'", quoteForMessage(line));
    frames_ = static_cast<std::uint64_t>(n);
    nextNonEmpty("'Frame Time: seconds'");
    double dt;
    if (f.size() != 3 || upper(std::string(f[0])) != "FRAME" || upper(std::string(f[1])) != "TIME:" ||
        !parseDouble(f[2], dt) || !(dt > 0) || !std::isfinite(dt) || !saneSampleRate(1.0 / dt))
      fail(lines_.lineNumber(), "'Frame Time: <seconds>' between 0.00001 and 10 (0.1 Hz to 100 kHz)", quoteForMessage(line));
    double rate = 1.0 / dt;
    header_.rate_hz = std::round(rate * 1000.0) / 1000.0;
    header_.samples = frames_;
    header_.keys.emplace_back("Frames", std::to_string(frames_));
    header_.keys.emplace_back("Frame Time", std::string(f[2]));
    header_.keys.emplace_back("Roots", std::to_string(roots()));
  }

  int roots() const {
    int r = 0;
    for (const auto& n : nodes_) r += n.parent < 0;
    return r;
  }

  void evaluate(PosRecord* records) {
    world_.resize(nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      const Node& n = nodes_[i];
      double t[3] = {n.offset[0], n.offset[1], n.offset[2]};
      double R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      for (std::size_t c = 0; c < n.channels.size(); ++c) {
        double v = values_[n.first_channel + c];
        int k = n.channels[c];
        if (k < 3) {
          t[k] += v;
          continue;
        }
        double a = v * kDeg, ca = std::cos(a), sa = std::sin(a);
        double Q[3][3];
        if (k == 3) {
          double q[3][3] = {{1, 0, 0}, {0, ca, -sa}, {0, sa, ca}};
          std::copy(&q[0][0], &q[0][0] + 9, &Q[0][0]);
        } else if (k == 4) {
          double q[3][3] = {{ca, 0, sa}, {0, 1, 0}, {-sa, 0, ca}};
          std::copy(&q[0][0], &q[0][0] + 9, &Q[0][0]);
        } else {
          double q[3][3] = {{ca, -sa, 0}, {sa, ca, 0}, {0, 0, 1}};
          std::copy(&q[0][0], &q[0][0] + 9, &Q[0][0]);
        }
        double M[3][3];
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s) M[r][s] = R[r][0] * Q[0][s] + R[r][1] * Q[1][s] + R[r][2] * Q[2][s];
        std::copy(&M[0][0], &M[0][0] + 9, &R[0][0]);
      }
      auto& w = world_[i];
      if (n.parent < 0) {
        std::copy(&R[0][0], &R[0][0] + 9, &w.R[0][0]);
        for (int r = 0; r < 3; ++r) w.p[r] = t[r];
      } else {
        const auto& pw = world_[n.parent];
        for (int r = 0; r < 3; ++r) {
          // Terms with an exact 0 coefficient are skipped so that a NaN in one position channel
          // (a missing coordinate) does not spread to the others through 0 * NaN.
          w.p[r] = pw.p[r];
          for (int k = 0; k < 3; ++k)
            if (pw.R[r][k] != 0) w.p[r] += pw.R[r][k] * t[k];
          for (int s = 0; s < 3; ++s) w.R[r][s] = pw.R[r][0] * R[0][s] + pw.R[r][1] * R[1][s] + pw.R[r][2] * R[2][s];
        }
      }
    }
    for (std::size_t c = 0; c < coils_.size(); ++c) {
      const Node& n = nodes_[coils_[c]];
      const auto& w = world_[coils_[c]];
      double len = std::sqrt(n.end[0] * n.end[0] + n.end[1] * n.end[1] + n.end[2] * n.end[2]);
      double o[3];
      for (int r = 0; r < 3; ++r) o[r] = (w.R[r][0] * n.end[0] + w.R[r][1] * n.end[1] + w.R[r][2] * n.end[2]) / len;
      PosRecord& rec = records[c];
      rec.x_mm = static_cast<float>(w.p[0]);
      rec.y_mm = static_cast<float>(w.p[1]);
      rec.z_mm = static_cast<float>(w.p[2]);
      rec.phi_deg = static_cast<float>(std::atan2(o[1], o[0]) / kDeg);
      rec.theta_deg = static_cast<float>(std::asin(std::max(-1.0, std::min(1.0, o[2]))) / kDeg);
      if (std::isnan(o[2])) rec.theta_deg = rec.phi_deg = std::nanf("");
      rec.rms = 0;
      rec.extra = 0;
    }
  }

  struct WorldT {
    double R[3][3];
    double p[3];
  };

  BinaryFileReader file_;
  TextLineReader lines_;
  SweepHeader header_;
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::uint64_t motion_line_ = 0;
  std::vector<Node> nodes_;
  std::vector<int> coils_;
  int total_channels_ = 0;
  std::uint64_t frames_ = 0, read_ = 0;
  std::vector<double> values_;
  std::vector<WorldT> world_;
};

}  // namespace

std::unique_ptr<PosSource> openBvhPosSource(const std::string& path, const PosReadOptions& options) {
  return std::make_unique<BvhPosSource>(path, options);
}

}  // namespace emalive::protocol::detail
