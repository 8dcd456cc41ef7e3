#include "server/daemon/layout_files.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "server/core/sim/sensor_layout_json.hpp"
#include "server/daemon/data_folders.hpp"
#include "protocol/read_file.hpp"

namespace emalive::server {
namespace {

namespace fs = std::filesystem;

core::SensorLayout readLayoutFile(const fs::path& path) {
  return core::layoutFromJson(protocol::readWholeFile(path.string(), "a readable sensor layout"), path.string());
}

}  // namespace

core::SensorLayout loadSensorLayout(const std::string& name) {
  if (name.empty()) throw UnknownLayoutError("sensor layout: empty name");
  const bool is_path = name.find('/') != std::string::npos || fs::path(name).extension() == ".json";
  if (is_path) return readLayoutFile(name);
  if (auto builtin = core::builtinLayout(name)) return *builtin;
  const fs::path file = layoutsFolder() / (name + ".json");
  std::error_code ec;
  if (fs::is_regular_file(file, ec)) {
    core::SensorLayout l = readLayoutFile(file);
    if (l.name.empty()) l.name = name;
    return l;
  }
  std::string known;
  for (const auto& n : knownLayoutNames()) known += (known.empty() ? "" : ", ") + n;
  throw UnknownLayoutError("unknown layout '" + name + "' (known: " + known + "; looked for " +
                           file.string() + ")");
}

std::vector<std::string> knownLayoutNames() {
  std::set<std::string> names = {"mngu0", "ag501-greek"};
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(layoutsFolder(), ec))
    if (e.path().extension() == ".json") names.insert(e.path().stem().string());
  return {names.begin(), names.end()};
}

}  // namespace emalive::server
