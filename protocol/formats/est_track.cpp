// EST_Track (Edinburgh Speech Tools; mngu0, MOCHA): ASCII header "EST_File Track", "key value"
// lines, "EST_Header_End\n", then per frame: time, break flag (if BreaksPresent), NumChannels
// values; float32 in the stated ByteOrder (01 = little, 10 = big endian) or whitespace-separated
// ASCII (DataType ascii), one frame per line.
//
// Mapping to PosRecords: channels named <sensor>_<field> are grouped by sensor (in order of first
// appearance); fields px py pz phi theta rms extra map one to one, a normal vector nx ny nz (or
// ox oy oz) gives phi/theta. Missing fields are NaN; a frame with break flag 0 is all NaN. Other
// channels are ignored. The writer uses exactly these seven field names per sensor.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

#include "protocol/format_error.hpp"
#include "protocol/formats/binary_file.hpp"
#include "protocol/formats/pos_source.hpp"
#include "protocol/formats/text_lines.hpp"
#include "protocol/math_constants.hpp"

namespace emalive::protocol::detail {

namespace {

constexpr double kEstDefaultRateHz = 200.0;  // mngu0 / AG500
const char* const kFieldNames[7] = {"px", "py", "pz", "phi", "theta", "rms", "extra"};
constexpr std::uint32_t kMaxEstChannels = 100000;
constexpr std::size_t kMaxHeaderLines = 200000;

struct SensorMap {
  int field[7] = {-1, -1, -1, -1, -1, -1, -1};  // EST channel index per PosRecord field
  int normal[3] = {-1, -1, -1};
};

double roundRate(double r) { return std::round(r * 1000.0) / 1000.0; }

class EstPosSource : public PosSource {
 public:
  EstPosSource(const std::string& path, const PosReadOptions& options) : file_(path), lines_(file_) {
    readHeader();
    // Read up to two frames ahead to learn the rate from the time column.
    for (int i = 0; i < 2 && read_frames_ < num_frames_; ++i) {
      ahead_.emplace_back();
      readRaw(ahead_.back());
    }
    header_.rate_hz = kEstDefaultRateHz;
    if (ahead_.size() == 2 && ahead_[1].time > ahead_[0].time) {
      header_.rate_hz = roundRate(1.0 / (static_cast<double>(ahead_[1].time) - ahead_[0].time));
      if (!saneSampleRate(header_.rate_hz))
        throw FormatError::inFile(path, "frame times 0.00001 to 10 s apart (a rate of 0.1 Hz to 100 kHz)",
                                  "times " + std::to_string(ahead_[0].time) + " and " + std::to_string(ahead_[1].time));
    }
    if (options.rate_hz > 0) header_.rate_hz = options.rate_hz;
  }
  const SweepHeader& header() const override { return header_; }

  bool next(PosRecord* records) override {
    if (ahead_index_ < ahead_.size()) {
      frame_ = std::move(ahead_[ahead_index_++]);
      if (ahead_index_ == ahead_.size()) ahead_.clear(), ahead_index_ = 0;
    } else {
      if (read_frames_ >= num_frames_) {
        checkEnd();
        return false;
      }
      readRaw(frame_);
    }
    toRecords(records);
    checkNoInf(file_.path(), records, header_.channels, sample_, !binary_, frame_.where);
    ++sample_;
    return true;
  }

 private:
  struct RawFrame {
    float time = 0;
    bool valid = true;
    std::vector<float> values;
    std::uint64_t where = 0;  // byte offset (binary) or line (ascii)
  };

  [[noreturn]] void headerError(const std::string& expected, const std::string& found) {
    throw FormatError::atLine(file_.path(), lines_.lineNumber(), expected, found);
  }

  void readHeader() {
    std::string line;
    if (!lines_.next(line) || line.rfind("EST_File", 0) != 0)
      throw FormatError::atOffset(file_.path(), 0, "the magic 'EST_File Track'", quoteForMessage(line));
    std::vector<std::string_view> f;
    splitFields(line, f);
    if (f.size() < 2 || f[1] != "Track") headerError("'EST_File Track'", quoteForMessage(line));
    header_.format = SweepFormat::EstTrack;
    header_.transmitters = 0;
    header_.keys.emplace_back("EST_File", "Track");
    std::map<std::string, std::string> values;
    std::vector<std::pair<long long, std::string>> names;
    bool ended = false;
    for (std::size_t n = 0; n < kMaxHeaderLines && lines_.next(line); ++n) {
      splitFields(line, f);
      if (f.empty() || f[0][0] == ';') continue;
      if (f[0] == "EST_Header_End") {
        ended = true;
        break;
      }
      std::string key(f[0]);
      std::size_t vstart = line.find(f[0]) + f[0].size();
      std::string value = line.substr(vstart);
      value.erase(0, value.find_first_not_of(" \t"));
      header_.keys.emplace_back(key, value);
      values[key] = value;
      if (key.rfind("Channel_", 0) == 0) {
        long long k;
        if (!parseInt64(std::string_view(key).substr(8), k) || k < 0)
          headerError("Channel_<number> <name>", quoteForMessage(key));
        names.emplace_back(k, value);
      }
    }
    if (!ended) headerError("EST_Header_End", "end of file or an endless header");
    data_offset_ = lines_.lineOffset() + line.size() + 1;

    auto intKey = [&](const char* key, long long lo, long long hi) {
      auto it = values.find(key);
      long long v;
      if (it == values.end()) throw FormatError::inFile(file_.path(), std::string("a '") + key + "' header line", "none");
      if (!parseInt64(it->second, v) || v < lo || v > hi)
        throw FormatError::inFile(file_.path(), std::string(key) + " between " + std::to_string(lo) + " and " +
                                                    std::to_string(hi), quoteForMessage(it->second));
      return v;
    };
    num_frames_ = static_cast<std::uint64_t>(intKey("NumFrames", 0, (1ll << 40)));
    num_channels_ = static_cast<std::size_t>(intKey("NumChannels", 1, kMaxEstChannels));
    binary_ = values.count("DataType") && values["DataType"] == "binary";
    breaks_ = values.count("BreaksPresent") && values["BreaksPresent"] != "false";
    swap_ = false;
    if (binary_ && values.count("ByteOrder")) {
      const std::string& bo = values["ByteOrder"];
      if (bo != "01" && bo != "10")
        throw FormatError::inFile(file_.path(), "ByteOrder 01 or 10", quoteForMessage(bo));
      swap_ = (bo == "10") == kHostLittleEndian;
    }
    std::vector<std::string> channel(num_channels_);
    for (auto& [k, name] : names) {
      if (k >= static_cast<long long>(num_channels_))
        throw FormatError::inFile(file_.path(), "Channel_k with k < NumChannels " + std::to_string(num_channels_),
                                  "Channel_" + std::to_string(k));
      channel[k] = name;
    }
    mapChannels(channel);
    header_.samples = num_frames_;
    if (binary_) {
      frame_bytes_ = 4 * (1 + (breaks_ ? 1 : 0) + num_channels_);
      std::uint64_t have = file_.size() >= data_offset_ ? file_.size() - data_offset_ : 0;
      std::uint64_t need = num_frames_ * frame_bytes_;
      if (have < need)
        throw FormatError::atOffset(file_.path(), data_offset_ + have / frame_bytes_ * frame_bytes_,
                                    std::to_string(num_frames_) + " frames of " + std::to_string(frame_bytes_) +
                                        " bytes (NumFrames)",
                                    std::to_string(have / frame_bytes_) + " whole frames (truncated file?)");
      if (have > need)
        throw FormatError::atOffset(file_.path(), data_offset_ + need, "the end of the file after NumFrames frames",
                                    std::to_string(have - need) + " more bytes");
      file_.seek(data_offset_);
      buffer_.resize(frame_bytes_ / 4);
    }
  }

  void mapChannels(const std::vector<std::string>& channel) {
    std::map<std::string, int> index;
    for (std::size_t c = 0; c < channel.size(); ++c) {
      const std::string& name = channel[c];
      std::size_t us = name.rfind('_');
      if (us == std::string::npos || us == 0) continue;
      std::string sensor = name.substr(0, us), field = name.substr(us + 1);
      int k = -1, n = -1;
      for (int i = 0; i < 7; ++i)
        if (field == kFieldNames[i]) k = i;
      if (field == "nx" || field == "ox") n = 0;
      if (field == "ny" || field == "oy") n = 1;
      if (field == "nz" || field == "oz") n = 2;
      if (k < 0 && n < 0) continue;
      auto it = index.find(sensor);
      if (it == index.end()) {
        it = index.emplace(sensor, static_cast<int>(sensors_.size())).first;
        sensors_.emplace_back();
        header_.channel_names.push_back(sensor);
      }
      if (k >= 0) sensors_[it->second].field[k] = static_cast<int>(c);
      if (n >= 0) sensors_[it->second].normal[n] = static_cast<int>(c);
    }
    bool any_position = false;
    for (const auto& s : sensors_) any_position = any_position || s.field[0] >= 0;
    if (!any_position)
      throw FormatError::inFile(file_.path(), "position channels named <sensor>_px, _py, _pz",
                                channel.empty() ? "no channels" : "channels like " + quoteForMessage(channel[0]));
    header_.channels = static_cast<int>(sensors_.size());
  }

  void readRaw(RawFrame& f) {
    f.values.resize(num_channels_);
    if (binary_) {
      f.where = file_.offset();
      if (file_.read(buffer_.data(), frame_bytes_) != frame_bytes_)
        throw FormatError::atOffset(file_.path(), f.where, "a whole frame", "end of file (file shrank?)");
      if (swap_) byteSwap32(buffer_.data(), buffer_.size());
      f.time = buffer_[0];
      f.valid = !breaks_ || buffer_[1] != 0.0f;
      std::memcpy(f.values.data(), buffer_.data() + (breaks_ ? 2 : 1), 4 * num_channels_);
    } else {
      std::string line;
      std::vector<std::string_view> t;
      do {
        if (!lines_.next(line))
          throw FormatError::atLine(file_.path(), lines_.lineNumber() + 1,
                                    std::to_string(num_frames_) + " frame lines (NumFrames)",
                                    "end of file after " + std::to_string(read_frames_));
        splitFields(line, t);
      } while (t.empty());
      f.where = lines_.lineNumber();
      std::size_t want = 1 + (breaks_ ? 1 : 0) + num_channels_;
      if (t.size() != want)
        throw FormatError::atLine(file_.path(), f.where,
                                  std::to_string(want) + " fields (time, break, NumChannels values)",
                                  std::to_string(t.size()) + " fields");
      if (!parseFloat(t[0], f.time)) throw FormatError::atLine(file_.path(), f.where, "a time", quoteForMessage(t[0]));
      float b = 1;
      if (breaks_ && !parseFloat(t[1], b))
        throw FormatError::atLine(file_.path(), f.where, "a break flag 0 or 1", quoteForMessage(t[1]));
      f.valid = b != 0.0f;
      for (std::size_t i = 0; i < num_channels_; ++i)
        if (!parseFloat(t[want - num_channels_ + i], f.values[i]))
          throw FormatError::atLine(file_.path(), f.where, "a number in field " + std::to_string(want - num_channels_ + i + 1),
                                    quoteForMessage(t[want - num_channels_ + i]));
    }
    ++read_frames_;
  }

  void checkEnd() {
    if (binary_ || ended_checked_) return;
    ended_checked_ = true;
    std::string line;
    std::vector<std::string_view> t;
    while (lines_.next(line)) {
      splitFields(line, t);
      if (!t.empty())
        throw FormatError::atLine(file_.path(), lines_.lineNumber(), "the end of the file after NumFrames frames",
                                  quoteForMessage(line));
    }
  }

  void toRecords(PosRecord* records) const {
    const float nan = std::nanf("");
    for (std::size_t s = 0; s < sensors_.size(); ++s) {
      float* out = &records[s].x_mm;
      const SensorMap& m = sensors_[s];
      for (int k = 0; k < 7; ++k) out[k] = m.field[k] >= 0 ? frame_.values[m.field[k]] : nan;
      if (m.field[3] < 0 && m.field[4] < 0 && m.normal[0] >= 0 && m.normal[1] >= 0 && m.normal[2] >= 0) {
        double x = frame_.values[m.normal[0]], y = frame_.values[m.normal[1]], z = frame_.values[m.normal[2]];
        double r = std::sqrt(x * x + y * y + z * z);
        if (r > 0) {
          out[3] = static_cast<float>(std::atan2(y, x) * kDegPerRad);
          out[4] = static_cast<float>(std::asin(std::max(-1.0, std::min(1.0, z / r))) * kDegPerRad);
        }
      }
      if (!frame_.valid)
        for (int k = 0; k < 7; ++k) out[k] = nan;
    }
  }

  BinaryFileReader file_;
  TextLineReader lines_;
  SweepHeader header_;
  std::vector<SensorMap> sensors_;
  std::uint64_t num_frames_ = 0, read_frames_ = 0, data_offset_ = 0, sample_ = 0;
  std::size_t num_channels_ = 0, frame_bytes_ = 0;
  bool binary_ = false, breaks_ = false, swap_ = false, ended_checked_ = false;
  std::vector<float> buffer_;
  std::vector<RawFrame> ahead_;
  std::size_t ahead_index_ = 0;
  RawFrame frame_;
};

class EstPosSink : public PosSink {
 public:
  EstPosSink(const std::string& path, const SweepHeader& header, const PosWriteOptions& options)
      : channels_(header.channels), rate_hz_(header.rate_hz), ascii_(options.est_ascii),
        swap_(options.est_big_endian == kHostLittleEndian), file_(path) {
    if (!(rate_hz_ > 0)) throw FormatError::inFile(path, "a positive rate for EST times", std::to_string(rate_hz_));
    declared_ = header.samples;
    std::string h = "EST_File Track\n";
    h += ascii_ ? "DataType ascii\n" : std::string("DataType binary\nByteOrder ") + (options.est_big_endian ? "10\n" : "01\n");
    h += "NumFrames ";
    frames_offset_ = h.size();
    char buf[32];
    if (declared_) std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(*declared_));
    else std::snprintf(buf, sizeof buf, "%010d", 0);
    frames_width_ = std::strlen(buf);
    h += buf;
    h += "\nNumChannels " + std::to_string(7 * channels_) + "\n";
    if (ascii_) h += "NumAuxChannels 0\n";
    h += "EqualSpace 1\nBreaksPresent true\n";
    if (!ascii_) h += "CommentChar ;\n\n";
    for (int c = 0; c < channels_; ++c) {
      std::string sensor = c < static_cast<int>(header.channel_names.size()) && !header.channel_names[c].empty()
                               ? header.channel_names[c] : "ch" + std::to_string(c + 1);
      for (char& ch : sensor)
        if (ch == ' ' || ch == '\t') ch = '_';
      for (int k = 0; k < 7; ++k)
        h += "Channel_" + std::to_string(7 * c + k) + " " + sensor + "_" + kFieldNames[k] + "\n";
    }
    h += "EST_Header_End\n";
    file_.write(h.data(), h.size());
    frame_.resize(2 + 7 * channels_);
  }
  void write(const PosRecord* records) override {
    float t = static_cast<float>(static_cast<double>(written_) / rate_hz_);
    if (ascii_) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%f\t1\t", static_cast<double>(t));
      line_ = buf;
      const float* v = &records[0].x_mm;
      for (int i = 0; i < 7 * channels_; ++i) {
        if (i) line_ += ' ';
        line_ += formatFloat(v[i]);
      }
      line_ += '\n';
      file_.write(line_.data(), line_.size());
    } else {
      frame_[0] = t;
      frame_[1] = 1.0f;
      std::memcpy(frame_.data() + 2, records, sizeof(PosRecord) * channels_);
      if (swap_) byteSwap32(frame_.data(), frame_.size());
      file_.write(frame_.data(), 4 * frame_.size());
    }
    ++written_;
  }
  void flush() override { file_.flush(); }
  void sync() override { file_.sync(); }
  void close() override {
    if (!file_.isOpen()) return;
    if (!declared_ || *declared_ != written_) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%0*llu", static_cast<int>(frames_width_), static_cast<unsigned long long>(written_));
      if (std::strlen(buf) != frames_width_) {
        file_.close();
        throw FormatError::inFile(file_.path(), "at most the announced " + std::to_string(declared_.value_or(0)) + " frames",
                                  std::to_string(written_));
      }
      file_.patch(frames_offset_, buf, frames_width_);
    }
    file_.close();
  }

 private:
  int channels_;
  double rate_hz_;
  bool ascii_, swap_;
  BinaryFileWriter file_;
  std::optional<std::uint64_t> declared_;
  std::size_t frames_offset_ = 0, frames_width_ = 0;
  std::uint64_t written_ = 0;
  std::vector<float> frame_;
  std::string line_;
};

}  // namespace

std::unique_ptr<PosSource> openEstPosSource(const std::string& path, const PosReadOptions& options) {
  return std::make_unique<EstPosSource>(path, options);
}

std::unique_ptr<PosSink> openEstPosSink(const std::string& path, const SweepHeader& header,
                                        const PosWriteOptions& options) {
  return std::make_unique<EstPosSink>(path, header, options);
}

}  // namespace emalive::protocol::detail
