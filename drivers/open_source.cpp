// openSource: URI -> the matching FrameSource (not started).
#include <type_traits>

#include "drivers/frame_source.hpp"
#include "drivers/replay/replay_source.hpp"
#include "drivers/serial/serial_source.hpp"
#include "drivers/source_uri.hpp"
#include "drivers/synth/synth_source.hpp"
#include "drivers/usb/usb_source.hpp"

namespace emalive::drivers {

std::unique_ptr<FrameSource> openSource(std::string_view uri) {
  SourceSpec spec = parseSourceUri(uri);
  return std::visit(
      [&](const auto& o) -> std::unique_ptr<FrameSource> {
        using T = std::decay_t<decltype(o)>;
        if constexpr (std::is_same_v<T, ReplayOptions>) {
          return std::make_unique<ReplaySource>(o);
        } else if constexpr (std::is_same_v<T, SerialOptions>) {
          return std::make_unique<SerialSource>(o);
        } else if constexpr (std::is_same_v<T, UsbOptions>) {
          return std::make_unique<UsbSource>(o);
        } else {
          SynthGeneratorFactory factory = synthGeneratorFactory();
          if (!factory)
            throw SourceUriError("source URI '" + std::string(uri) +
                                 "': no simulator is registered in this program for synth:");
          return std::make_unique<SynthSource>(o, factory(o));
        }
      },
      spec);
}

}  // namespace emalive::drivers
