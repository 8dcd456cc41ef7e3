#pragma once
// Device link over USB: libusb-1.0, asynchronous bulk IN transfers (several in flight) on the
// configured endpoint of the claimed interface, bytes into the link decoder. The device is found
// by VID:PID (and iSerialNumber, if given) by polling every poll_ms; when it disappears
// (LIBUSB_TRANSFER_NO_DEVICE, submit failing with LIBUSB_ERROR_NO_DEVICE, or a transfer error)
// the source cancels its transfers, waits for them, releases the device, reports Disconnected
// with the reason, and polls again. One thread runs libusb's events; stop() interrupts it.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/source_base.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/link/link_decoder.hpp"

struct libusb_context;
struct libusb_device_handle;
struct libusb_transfer;

namespace emalive::drivers {

class UsbSource : public SourceBase {
 public:
  explicit UsbSource(const UsbOptions& options);
  ~UsbSource() override;

  void start(FrameSink& sink) override;
  void stop() override;
  double rateHz() const override { return protocol::kAg500RateHz; }
  std::optional<protocol::FrameKind> frameKind() const override { return protocol::FrameKind::Amplitudes; }

 private:
  void run();
  libusb_device_handle* findAndOpen(std::string& why_not);
  void stream(libusb_device_handle* handle);
  void waitPoll();
  static void onTransfer(libusb_transfer* transfer);
  void handleTransfer(libusb_transfer* transfer);

  UsbOptions options_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::atomic<libusb_context*> ctx_{nullptr};
  std::mutex wait_mutex_;
  std::condition_variable wait_cv_;
  // Source thread only (libusb calls back on the thread that handles events: ours).
  int in_flight_ = 0;
  bool gone_ = false;
  std::string gone_reason_;
  std::int64_t last_frame_ns_ = 0;
  protocol::link::LinkDecoder decoder_;
};

// Names a libusb error code (LIBUSB_ERROR_*) for status reasons, e.g. "LIBUSB_ERROR_NO_DEVICE".
std::string usbErrorName(int code);

}  // namespace emalive::drivers
