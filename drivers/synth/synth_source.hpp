#pragma once
// The simulator as a live source. drivers/ never links emalive_core: the program passes in a
// generator (the core simulator, wrapped) through setSynthGeneratorFactory; openSource("synth:…")
// asks that factory for a generator built from the URI's options.
#include <functional>
#include <memory>

#include "drivers/paced_source.hpp"
#include "drivers/source_uri.hpp"

namespace emalive::drivers {

// Fills frame.amp and frame.valid_mask of the next frame (seq and t_device_s are set by the
// source: frame k has seq k and t_device_s = k / rate). Returns false at the end of the stream.
using SynthGenerator = std::function<bool(protocol::AmpFrame& frame)>;
using SynthGeneratorFactory = std::function<SynthGenerator(const SynthOptions& options)>;

// Registers the factory used by openSource("synth:…"); call once at program start. An empty
// factory unregisters. Thread-safe.
void setSynthGeneratorFactory(SynthGeneratorFactory factory);
// The registered factory (empty if none).
SynthGeneratorFactory synthGeneratorFactory();

class SynthSource : public PacedSource {
 public:
  SynthSource(const SynthOptions& options, SynthGenerator generator,
              std::shared_ptr<Clock> clock = nullptr);
  ~SynthSource() override;

 protected:
  bool produce(protocol::AmpFrame& frame) override;

 private:
  SynthGenerator generator_;
  std::uint64_t k_ = 0;
};

}  // namespace emalive::drivers
