// Fuzz target: the WebSocket control-message parser (protocol/messages/client_message). Any
// input must give a message or an error code, never a crash; a parsed subscribe must hold
// values inside the documented ranges.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "protocol/messages/client_message.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace emalive::protocol;
  const ParseResult r = parseClientMessage(std::string_view(reinterpret_cast<const char*>(data), size));
  if (r.message) {
    if (auto* s = std::get_if<SubscribeRequest>(&*r.message))
      if (s->rate_hz && !(*s->rate_hz > 0 && *s->rate_hz <= 10000)) std::abort();
    if (auto* c = std::get_if<CommandRequest>(&*r.message))
      if (c->id.size() > 64) std::abort();
  } else if (r.error.message.empty()) {
    std::abort();
  }
  return 0;
}
