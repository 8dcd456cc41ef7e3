#include "protocol/device/cs5_layout.hpp"

#include <array>

#include "protocol/format_error.hpp"

namespace emalive::protocol {
namespace {

constexpr std::array<Cs5LayoutInfo, kCs5Layouts> kTable{{
    {Cs5Layout::Ag500, "ag500", "AG500", 12, 6, false, cs5ReplyBytes(12, 6, false), 200.0},
    {Cs5Layout::Ag501x12, "ag501-12", "AG501", 12, 9, false, cs5ReplyBytes(12, 9, false), 250.0},
    {Cs5Layout::Ag501x16, "ag501-16", "AG501", 16, 9, false, cs5ReplyBytes(16, 9, false), 250.0},
    {Cs5Layout::Ag501x24, "ag501-24", "AG501", 24, 9, true, cs5ReplyBytes(24, 9, true), 250.0},
}};

}  // namespace

const Cs5LayoutInfo& cs5LayoutInfo(Cs5Layout layout) { return kTable[static_cast<std::size_t>(layout) % kTable.size()]; }

const Cs5LayoutInfo& cs5LayoutAt(int index) { return kTable[static_cast<std::size_t>(index) % kTable.size()]; }

std::optional<Cs5Layout> cs5LayoutForSize(std::size_t bytes) {
  for (const auto& l : kTable)
    if (l.reply_bytes == bytes) return l.layout;
  return std::nullopt;
}

std::string cs5ValidSizesText() {
  return "960 (AG500), 1248 (AG501 12 channels), 1648 (AG501 16 channels) or 3120 bytes (AG501 24 channels)";
}

Cs5Layout cs5LayoutFromSize(std::size_t bytes) {
  if (auto l = cs5LayoutForSize(bytes)) return *l;
  throw FormatError::inFile("cs5 data reply", "a reply of " + cs5ValidSizesText(), std::to_string(bytes) + " bytes");
}

std::optional<Cs5Layout> cs5LayoutByName(std::string_view name) {
  for (const auto& l : kTable)
    if (name == l.name) return l.layout;
  return std::nullopt;
}

std::string cs5LayoutDescription(Cs5Layout layout) {
  const Cs5LayoutInfo& l = cs5LayoutInfo(layout);
  const std::string size = " (" + std::to_string(l.reply_bytes) + "-byte replies)";
  if (layout == Cs5Layout::Ag500) return "AG500 12 sensors x 6 transmitters" + size;
  return std::string("AG501 ") + std::to_string(l.sensors) + " channels" + (l.head_block ? " with head block" : "") + size;
}

}  // namespace emalive::protocol
