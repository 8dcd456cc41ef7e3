#pragma once
// The simulator as a live source. drivers/ never links emalive_core: the program passes in a
// generator factory (the core simulator, wrapped) where it opens the source
// (SourceContext::synth_generator, open_source.hpp), which builds a generator from the URI's
// options.
#include <functional>
#include <memory>

#include "drivers/paced_source.hpp"
#include "drivers/source_uri.hpp"

namespace emalive::drivers {

// Fills frame.amp and frame.valid_mask of the next frame (seq and t_device_s are set by the
// source: frame k has seq k and t_device_s = k / rate). Returns false at the end of the stream.
using SynthGenerator = std::function<bool(protocol::Frame& frame)>;
using SynthGeneratorFactory = std::function<SynthGenerator(const SynthOptions& options)>;

class SynthSource : public PacedSource {
 public:
  SynthSource(const SynthOptions& options, SynthGenerator generator,
              std::shared_ptr<Clock> clock = nullptr);
  ~SynthSource() override;
  std::optional<protocol::FrameKind> frameKind() const override { return protocol::FrameKind::Amplitudes; }

 protected:
  bool produce(protocol::Frame& frame) override;

 private:
  SynthGenerator generator_;
  std::uint64_t k_ = 0;
};

}  // namespace emalive::drivers
