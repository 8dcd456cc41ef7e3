#pragma once
// Opening the frame source named on a command line (record, fake-device): the simulated ones
// (replay:builtin, synth:) included; a bad URI is a usage error (exit 2) naming what is wrong.
#include <memory>
#include <string>

#include "drivers/frame_source.hpp"
#include "server/daemon/builtin_session.hpp"

namespace emalive::cli {

// `builtin` owns the built-in session's file when the URI names it; it must outlive the source.
std::unique_ptr<drivers::FrameSource> openCliSource(const std::string& uri, std::unique_ptr<server::BuiltinSession>& builtin);

}  // namespace emalive::cli
