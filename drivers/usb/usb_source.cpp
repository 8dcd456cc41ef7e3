#include "drivers/usb/usb_source.hpp"

#include <libusb.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>

#include "drivers/clock.hpp"

namespace emalive::drivers {
namespace {

std::string hex4(std::uint16_t v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04x", v);
  return b;
}

}  // namespace

std::string usbErrorName(int code) { return libusb_error_name(code); }

UsbSource::UsbSource(const UsbOptions& options) : options_(options) {
  char id[16];
  std::snprintf(id, sizeof id, "%04x:%04x", options.vid, options.pid);
  setDevice(ag500LinkDevice("AG500 (device link over USB)", id));
}

UsbSource::~UsbSource() { stop(); }

void UsbSource::start(FrameSink& sink) {
  sink_ = &sink;
  thread_ = std::thread([this] { run(); });
}

void UsbSource::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(wait_mutex_);
    stopping_ = true;
  }
  wait_cv_.notify_all();
  if (libusb_context* ctx = ctx_.load()) libusb_interrupt_event_handler(ctx);
  thread_.join();
  setStatusQuiet(SourceState::Disconnected, "stopped");
}

void UsbSource::waitPoll() {
  std::unique_lock<std::mutex> lock(wait_mutex_);
  wait_cv_.wait_for(lock, std::chrono::milliseconds(options_.poll_ms), [&] { return stopping_.load(); });
}

void UsbSource::run() {
  libusb_context* ctx = nullptr;
  try {
    int rc = libusb_init(&ctx);
    if (rc != 0) {
      setStatus(SourceState::Error, "libusb_init: " + usbErrorName(rc));
      return;
    }
    ctx_ = ctx;
    if (stopping_) libusb_interrupt_event_handler(ctx);
    setStatus(SourceState::Connecting);
    bool ever_opened = false;
    while (!stopping_) {
      std::string why;
      libusb_device_handle* handle = findAndOpen(why);
      if (!handle) {
        setStatus(SourceState::Disconnected, why);
        waitPoll();
        continue;
      }
      if (ever_opened) addReconnect();
      ever_opened = true;
      stream(handle);
      libusb_release_interface(handle, options_.interface_number);
      libusb_close(handle);
      if (!stopping_) {
        setStatus(SourceState::Disconnected, gone_reason_);
        waitPoll();
      }
    }
  } catch (const std::exception& e) {
    setStatus(SourceState::Error, e.what());
  } catch (...) {
    setStatus(SourceState::Error, "unknown exception in the USB thread");
  }
  ctx_ = nullptr;
  if (ctx) libusb_exit(ctx);
}

libusb_device_handle* UsbSource::findAndOpen(std::string& why_not) {
  libusb_context* ctx = ctx_.load();
  const std::string name = "usb " + hex4(options_.vid) + ":" + hex4(options_.pid);
  libusb_device** list = nullptr;
  ssize_t n = libusb_get_device_list(ctx, &list);
  if (n < 0) {
    why_not = "libusb_get_device_list: " + usbErrorName(static_cast<int>(n));
    return nullptr;
  }
  why_not = name + ": no such device";
  libusb_device_handle* found = nullptr;
  for (ssize_t i = 0; i < n && !found; ++i) {
    libusb_device_descriptor d;
    if (libusb_get_device_descriptor(list[i], &d) != 0) continue;
    if (d.idVendor != options_.vid || d.idProduct != options_.pid) continue;
    libusb_device_handle* h = nullptr;
    int rc = libusb_open(list[i], &h);
    if (rc != 0) {
      why_not = name + ": open: " + usbErrorName(rc);
      continue;
    }
    if (!options_.serial.empty()) {
      unsigned char s[256] = {};
      int len = d.iSerialNumber ? libusb_get_string_descriptor_ascii(h, d.iSerialNumber, s, sizeof s - 1) : 0;
      if (len < 0 || std::string(reinterpret_cast<char*>(s), static_cast<std::size_t>(len)) != options_.serial) {
        why_not = name + ": no device with serial '" + options_.serial + "'";
        libusb_close(h);
        continue;
      }
    }
    libusb_set_auto_detach_kernel_driver(h, 1);  // not supported everywhere; harmless if not
    rc = libusb_claim_interface(h, options_.interface_number);
    if (rc != 0) {
      why_not = name + ": claim interface " + std::to_string(options_.interface_number) + ": " +
                usbErrorName(rc);
      libusb_close(h);
      continue;
    }
    found = h;
  }
  libusb_free_device_list(list, 1);
  return found;
}

void UsbSource::stream(libusb_device_handle* handle) {
  libusb_context* ctx = ctx_.load();
  gone_ = false;
  gone_reason_.clear();
  decoder_.discardBuffered();
  takeLinkCounters(decoder_.counters());
  last_frame_ns_ = steadyNowNs();
  setStatus(SourceState::Connecting, "device open, waiting for frames");

  const std::size_t size = static_cast<std::size_t>(options_.transfer_size);
  std::vector<std::unique_ptr<unsigned char[]>> buffers;
  std::vector<libusb_transfer*> transfers;
  in_flight_ = 0;
  for (int i = 0; i < options_.transfers; ++i) {
    libusb_transfer* t = libusb_alloc_transfer(0);
    if (!t) break;
    buffers.emplace_back(new unsigned char[size]);
    libusb_fill_bulk_transfer(t, handle, options_.endpoint, buffers.back().get(), static_cast<int>(size),
                              &UsbSource::onTransfer, this, 0);
    transfers.push_back(t);
    int rc = libusb_submit_transfer(t);
    if (rc != 0) {
      gone_ = true;
      gone_reason_ = "submit bulk IN transfer: " + usbErrorName(rc);
      break;
    }
    ++in_flight_;
  }

  bool cancelled = false;
  const std::int64_t stall_ns = static_cast<std::int64_t>(options_.stall_ms) * 1'000'000;
  while (in_flight_ > 0) {
    if ((stopping_ || gone_) && !cancelled) {
      for (libusb_transfer* t : transfers) libusb_cancel_transfer(t);  // errors: not in flight
      cancelled = true;
    }
    timeval tv{0, 50 * 1000};
    int rc = libusb_handle_events_timeout_completed(ctx, &tv, nullptr);
    if (rc != 0 && rc != LIBUSB_ERROR_INTERRUPTED && rc != LIBUSB_ERROR_TIMEOUT && !gone_) {
      gone_ = true;
      gone_reason_ = "libusb_handle_events: " + usbErrorName(rc);
    }
    if (!gone_ && steadyNowNs() - last_frame_ns_ >= stall_ns && status().state == SourceState::Streaming)
      setStatus(SourceState::Stalled, "no frame for " + std::to_string(options_.stall_ms) + " ms");
  }
  for (libusb_transfer* t : transfers) libusb_free_transfer(t);
  if (gone_reason_.empty()) gone_reason_ = "device closed";
}

void UsbSource::onTransfer(libusb_transfer* transfer) {
  static_cast<UsbSource*>(transfer->user_data)->handleTransfer(transfer);
}

void UsbSource::handleTransfer(libusb_transfer* t) {
  switch (t->status) {
    case LIBUSB_TRANSFER_COMPLETED: {
      if (t->actual_length > 0) {
        std::int64_t now = steadyNowNs();
        addBytes(static_cast<std::uint64_t>(t->actual_length));
        decoder_.feed(t->buffer, static_cast<std::size_t>(t->actual_length), now,
                      [&](const protocol::Frame& f) {
                        last_frame_ns_ = now;
                        takeLinkCounters(decoder_.counters());
                        deliver(f);
                      });
        takeLinkCounters(decoder_.counters());
      }
      break;
    }
    case LIBUSB_TRANSFER_TIMED_OUT:
      break;  // resubmit
    case LIBUSB_TRANSFER_CANCELLED:
      --in_flight_;
      return;
    case LIBUSB_TRANSFER_NO_DEVICE:
      if (!gone_) gone_reason_ = "device disconnected (LIBUSB_TRANSFER_NO_DEVICE)";
      gone_ = true;
      --in_flight_;
      return;
    default: {
      const char* what = t->status == LIBUSB_TRANSFER_STALL      ? "endpoint stalled"
                         : t->status == LIBUSB_TRANSFER_OVERFLOW ? "transfer overflow"
                                                                 : "transfer error";
      if (!gone_) gone_reason_ = std::string("bulk IN: ") + what;
      gone_ = true;
      --in_flight_;
      return;
    }
  }
  if (stopping_ || gone_) {
    --in_flight_;
    return;
  }
  int rc = libusb_submit_transfer(t);
  if (rc != 0) {
    if (!gone_) gone_reason_ = "resubmit bulk IN transfer: " + usbErrorName(rc);
    gone_ = true;
    --in_flight_;
  }
}

}  // namespace emalive::drivers
