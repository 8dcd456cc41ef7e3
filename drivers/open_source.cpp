#include "drivers/open_source.hpp"

#include <type_traits>

#include "drivers/cs5/cs5_source.hpp"
#include "drivers/frame_source.hpp"
#include "drivers/rtc3d/rtc3d_source.hpp"
#include "drivers/replay/replay_source.hpp"
#include "drivers/serial/serial_source.hpp"
#include "drivers/source_uri.hpp"
#include "drivers/synth/synth_source.hpp"
#include "drivers/usb/usb_source.hpp"

namespace emalive::drivers {

std::unique_ptr<FrameSource> openSource(std::string_view uri, const SourceContext& context) {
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
        } else if constexpr (std::is_same_v<T, Cs5Options>) {
          return makeCs5Source(o);
        } else if constexpr (std::is_same_v<T, Rtc3dOptions>) {
          return makeRtc3dSource(o);
        } else {
          if (!context.synth_generator)
            throw SourceUriError("source URI '" + std::string(uri) + "': this program has no simulator for synth:");
          return std::make_unique<SynthSource>(o, context.synth_generator(o));
        }
      },
      spec);
}

}  // namespace emalive::drivers
