#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include "protocol/format_error.hpp"
#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/bvh.hpp"
#include "protocol/formats/pos_source.hpp"
#include "protocol/formats/text_lines.hpp"
#include "protocol/math_constants.hpp"

namespace emalive::protocol {

namespace {

constexpr double kDeg = kDegPerRad;

std::string safeName(const std::string& in) {
  std::string out;
  for (char c : in) {
    bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    out += ok ? c : '_';
  }
  return out;
}

std::string formatDouble(double v) { return detail::formatFloat(static_cast<float>(v)); }

std::string headerText(const BvhLayout& layout, const std::string& frames) {
  const char* chan = layout.single_root
                         ? "CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation"
                         : "CHANNELS 6 XPosition YPosition ZPosition XRotation YRotation ZRotation";
  std::array<double, 3> e{layout.end_site[0], layout.end_site[1], layout.end_site[2]};
  double n = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  std::string end = "OFFSET " + formatDouble(e[0] / n) + " " + formatDouble(e[1] / n) + " " + formatDouble(e[2] / n);
  std::string out = "HIERARCHY\n";
  std::string ind = layout.single_root ? "\t" : "";
  if (layout.single_root) {
    std::string root = "EMA";
    for (const auto& name : layout.names)
      if (name == root) root = "EMA_root";
    out += "ROOT " + root + "\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n";
  }
  for (const auto& name : layout.names) {
    out += ind + (layout.single_root ? "JOINT " : "ROOT ") + name + "\n";
    out += ind + "{\n";
    out += ind + "\tOFFSET 0 0 0\n";
    out += ind + "\t" + chan + "\n";
    out += ind + "\tEnd Site\n" + ind + "\t{\n" + ind + "\t\t" + end + "\n" + ind + "\t}\n";
    out += ind + "}\n";
  }
  if (layout.single_root) out += "}\n";
  char ft[40];
  std::snprintf(ft, sizeof ft, "%.9g", 1.0 / layout.rate_hz);
  out += "MOTION\nFrames: " + frames + "\nFrame Time: " + ft + "\n";
  return out;
}

}  // namespace

std::array<double, 3> shortestArcEulerXyzDeg(const std::array<double, 3>& from, const std::array<double, 3>& to) {
  auto unit = [](std::array<double, 3> v) {
    double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return std::array<double, 3>{v[0] / n, v[1] / n, v[2] / n};
  };
  std::array<double, 3> e = unit(from), o = unit(to);
  double R[3][3];
  double c = e[0] * o[0] + e[1] * o[1] + e[2] * o[2];
  if (c > -1.0 + 1e-12) {
    // Rodrigues with v = e x o: R = I + [v]x + [v]x^2 / (1 + c)
    double v[3] = {e[1] * o[2] - e[2] * o[1], e[2] * o[0] - e[0] * o[2], e[0] * o[1] - e[1] * o[0]};
    double K[3][3] = {{0, -v[2], v[1]}, {v[2], 0, -v[0]}, {-v[1], v[0], 0}};
    double k = 1.0 / (1.0 + c);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double kk = 0;
        for (int m = 0; m < 3; ++m) kk += K[i][m] * K[m][j];
        R[i][j] = (i == j ? 1.0 : 0.0) + K[i][j] + kk * k;
      }
  } else {
    // Antiparallel: half turn about an axis perpendicular to e.
    std::array<double, 3> a = std::fabs(e[0]) < 0.9 ? std::array<double, 3>{0, -e[2], e[1]}
                                                    : std::array<double, 3>{e[2], 0, -e[0]};
    a = unit(a);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R[i][j] = 2 * a[i] * a[j] - (i == j ? 1.0 : 0.0);
  }
  // R = Rx(a) Ry(b) Rz(c): R02 = sin b, R12 = -sin a cos b, R22 = cos a cos b,
  // R01 = -cos b sin c, R00 = cos b cos c.
  double sb = std::max(-1.0, std::min(1.0, R[0][2]));
  double ax, by = std::asin(sb), cz;
  if (std::fabs(sb) < 1.0 - 1e-12) {
    ax = std::atan2(-R[1][2], R[2][2]);
    cz = std::atan2(-R[0][1], R[0][0]);
  } else {
    cz = 0;
    ax = std::atan2(R[2][1], R[1][1]);
  }
  return {ax * kDeg, by * kDeg, cz * kDeg};
}

BvhLayout bvhLayoutFor(const SweepHeader& header, bool single_root, std::array<float, 3> end_site) {
  BvhLayout layout;
  layout.rate_hz = header.rate_hz;
  layout.single_root = single_root;
  layout.end_site = end_site;
  std::set<std::string> used;
  for (int c = 0; c < header.channels; ++c) {
    std::string name = c < static_cast<int>(header.channel_names.size()) && !header.channel_names[c].empty()
                           ? safeName(header.channel_names[c]) : "ch" + std::to_string(c + 1);
    std::string unique = name;
    for (int k = 2; used.count(unique); ++k) unique = name + "_" + std::to_string(k);
    used.insert(unique);
    layout.names.push_back(unique);
  }
  return layout;
}

std::string bvhHeaderText(const BvhLayout& layout, std::uint64_t frames) {
  return headerText(layout, std::to_string(frames));
}

std::string bvhMotionLine(const BvhLayout& layout, const PosRecord* records) {
  std::string line;
  std::array<double, 3> e{layout.end_site[0], layout.end_site[1], layout.end_site[2]};
  for (std::size_t c = 0; c < layout.names.size(); ++c) {
    const PosRecord& r = records[c];
    std::array<double, 3> rot{NAN, NAN, NAN};
    if (std::isfinite(r.phi_deg) && std::isfinite(r.theta_deg))
      rot = shortestArcEulerXyzDeg(e, axisFromAngles(r.phi_deg, r.theta_deg));
    // Angles within 1e-9 degrees of zero are rounding noise of the arc (e.g. theta = -90 gives
    // an axis off by 6e-17); write them as 0.
    for (double& a : rot)
      if (std::fabs(a) < 1e-9) a = 0;
    const double v[6] = {r.x_mm, r.y_mm, r.z_mm, rot[0], rot[1], rot[2]};
    for (int k = 0; k < 6; ++k) {
      if (!line.empty()) line += ' ';
      line += formatDouble(v[k]);
    }
  }
  line += '\n';
  return line;
}

namespace detail {

namespace {

class BvhPosSink : public PosSink {
 public:
  BvhPosSink(const std::string& path, const SweepHeader& header, const PosWriteOptions& options)
      : file_(path) {
    if (!(header.rate_hz > 0)) throw FormatError::inFile(path, "a positive rate for Frame Time", std::to_string(header.rate_hz));
    layout_ = bvhLayoutFor(header, options.bvh_single_root, options.bvh_end_site);
    declared_ = header.samples;
    char buf[32];
    if (declared_) std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(*declared_));
    else std::snprintf(buf, sizeof buf, "%010d", 0);
    width_ = std::strlen(buf);
    std::string text = headerText(layout_, buf);
    offset_ = text.find("\nFrames: ") + 9;
    file_.write(text.data(), text.size());
  }
  void write(const PosRecord* records) override {
    std::string line = bvhMotionLine(layout_, records);
    file_.write(line.data(), line.size());
    ++written_;
  }
  void flush() override { file_.flush(); }
  void sync() override { file_.sync(); }
  void close() override {
    if (!file_.isOpen()) return;
    if (!declared_ || *declared_ != written_) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%0*llu", static_cast<int>(width_), static_cast<unsigned long long>(written_));
      if (std::strlen(buf) != width_) {
        file_.close();
        throw FormatError::inFile(file_.path(), "at most the announced frames", std::to_string(written_));
      }
      file_.patch(offset_, buf, width_);
    }
    file_.close();
  }

 private:
  BinaryFileWriter file_;
  BvhLayout layout_;
  std::optional<std::uint64_t> declared_;
  std::size_t offset_ = 0, width_ = 0;
  std::uint64_t written_ = 0;
};

}  // namespace

std::unique_ptr<PosSink> openBvhPosSink(const std::string& path, const SweepHeader& header,
                                        const PosWriteOptions& options) {
  return std::make_unique<BvhPosSink>(path, header, options);
}

}  // namespace detail
}  // namespace emalive::protocol
