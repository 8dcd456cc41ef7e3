#pragma once
// SIGINT and SIGTERM ask a long-running command (record, fake-device) to stop: while a
// StopSignals lives, either signal sets a flag the command's loop polls; the handlers that were
// there before are restored when it goes. One at a time (the flag is process-wide).
namespace emalive::cli {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // A signal arrived since construction or the last takeRequested().
  bool requested() const;
  // Whether a signal had arrived; clears the flag, so that a second signal can end a wait that
  // follows the first (fake-device's linger).
  bool takeRequested();
};

}  // namespace emalive::cli
