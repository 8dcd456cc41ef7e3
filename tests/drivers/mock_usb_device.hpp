#pragma once
// A scripted USB device under umockdev, for the USB driver's tests and the fault tests: it plays
// the device side of usbfs (URB submit, reap, discard) so libusb's real Linux backend runs
// unchanged.
#include <linux/usbdevice_fs.h>
#include <sys/ioctl.h>
#include <umockdev.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace emalive::test {

constexpr std::uint16_t kVid = 0x1209;
constexpr std::uint16_t kPid = 0xEA50;

// One scripted USB device: vendor-specific interface 0 with bulk IN endpoint 0x81; string 3 is
// its serial number. Answers usbfs ioctls on umockdev's thread.
class MockUsbDevice {
 public:
  MockUsbDevice(UMockdevTestbed* testbed, int bus, std::string serial)
      : testbed_(testbed), bus_(bus), serial_(std::move(serial)) {
    handler_ = umockdev_ioctl_base_new();
    g_signal_connect_after(handler_, "handle-ioctl", G_CALLBACK(&MockUsbDevice::onIoctl), this);
  }
  ~MockUsbDevice() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto* u : flying_) umockdev_ioctl_data_unref(u);
    for (auto* u : ready_) umockdev_ioctl_data_unref(u);
    for (auto* u : discarded_) umockdev_ioctl_data_unref(u);
    g_object_unref(handler_);
  }

  std::string sysPath() const { return "/sys/devices/usb" + std::to_string(bus_); }

  void plug() {
    char dev[64];
    std::snprintf(dev, sizeof dev, "/dev/bus/usb/%03d/001", bus_);
    ASSERT_TRUE(umockdev_testbed_attach_ioctl(testbed_, dev, handler_, nullptr));
    char vid[8], pid[8];
    std::snprintf(vid, sizeof vid, "%02x%02x", kVid & 0xFF, kVid >> 8);
    std::snprintf(pid, sizeof pid, "%02x%02x", kPid & 0xFF, kPid >> 8);
    std::string descriptors = std::string("12010002ff000040") + vid + pid + "0001010203" + "01" +  // device
                              "0902190001010080" + "32" +                                         // config
                              "090400000" + "1ff000000" +                                        // interface
                              "0705810200020" + "0";                                              // endpoint
    std::string b = std::to_string(bus_);
    char busnum[8];
    std::snprintf(busnum, sizeof busnum, "%03d", bus_);
    std::string text = "P: /devices/usb" + b + "\nN: bus/usb/" + busnum + "/001\nE: SUBSYSTEM=usb\n" +
                       "E: DRIVER=usb\nE: BUSNUM=" + busnum + "\nE: DEVNUM=001\nE: DEVNAME=/dev/bus/usb/" +
                       busnum + "/001\nE: DEVTYPE=usb_device\nA: bConfigurationValue=1\\n\nA: busnum=" + b +
                       "\\n\nA: devnum=1\\n\nA: speed=480\\n\nH: descriptors=" + descriptors + "\n";
    ASSERT_TRUE(umockdev_testbed_add_from_string(testbed_, text.c_str(), nullptr));
  }

  // The cable is pulled: pending URBs complete with -ESHUTDOWN, then usbfs answers ENODEV, and
  // the device leaves the bus (hotplug "remove").
  void unplug() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      unplugged_ = true;
    }
    umockdev_testbed_uevent(testbed_, sysPath().c_str(), "remove");
    umockdev_testbed_remove_device(testbed_, sysPath().c_str());
  }

  // Bytes the device will return on its bulk IN endpoint, at most chunk per URB.
  void send(const std::vector<std::uint8_t>& bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    out_.insert(out_.end(), bytes.begin(), bytes.end());
  }
  std::size_t maxInFlight() {
    std::lock_guard<std::mutex> lock(mutex_);
    return max_in_flight_;
  }
  bool claimed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return claimed_;
  }

 private:
  static gboolean onIoctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer self) {
    return static_cast<MockUsbDevice*>(self)->handle(client);
  }

  static usbdevfs_urb* urbOf(UMockdevIoctlData* d) { return reinterpret_cast<usbdevfs_urb*>(d->data); }

  void reapInto(UMockdevIoctlClient* client, UMockdevIoctlData* urb_data) {
    UMockdevIoctlData* ptr = umockdev_ioctl_data_resolve(umockdev_ioctl_client_get_arg(client), 0, sizeof(gpointer), nullptr);
    umockdev_ioctl_data_set_ptr(ptr, 0, urb_data);
    umockdev_ioctl_data_unref(ptr);
    umockdev_ioctl_client_complete(client, 0, 0);
  }

  gboolean handle(UMockdevIoctlClient* client) {
    std::lock_guard<std::mutex> lock(mutex_);
    const unsigned long request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
    switch (request) {
      case USBDEVFS_GET_CAPABILITIES: {
        UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(guint32), nullptr);
        *reinterpret_cast<guint32*>(d->data) = USBDEVFS_CAP_BULK_CONTINUATION | USBDEVFS_CAP_NO_PACKET_SIZE_LIM |
                                               USBDEVFS_CAP_REAP_AFTER_DISCONNECT | USBDEVFS_CAP_ZERO_PACKET;
        umockdev_ioctl_data_unref(d);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      case USBDEVFS_GETDRIVER:
      case USBDEVFS_IOCTL:  // "disconnect the kernel driver": there is none
        umockdev_ioctl_client_complete(client, -1, ENODATA);  // no kernel driver bound
        return TRUE;
      case USBDEVFS_CLAIMINTERFACE:
        claimed_ = !unplugged_;
        umockdev_ioctl_client_complete(client, unplugged_ ? -1 : 0, unplugged_ ? ENODEV : 0);
        return TRUE;
      case USBDEVFS_RELEASEINTERFACE:
      case USBDEVFS_CLEAR_HALT:
      case USBDEVFS_RESET:
      case USBDEVFS_RESETEP:
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      case USBDEVFS_SUBMITURB: {
        if (unplugged_) {
          umockdev_ioctl_client_complete(client, -1, ENODEV);
          return TRUE;
        }
        UMockdevIoctlData* urb_data = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), nullptr);
        usbdevfs_urb* urb = urbOf(urb_data);
        if (urb->type == USBDEVFS_URB_TYPE_CONTROL) {
          answerControl(urb_data);
          ready_.push_back(urb_data);
        } else if (urb->type == USBDEVFS_URB_TYPE_BULK && urb->endpoint == 0x81) {
          flying_.push_back(urb_data);
          max_in_flight_ = std::max(max_in_flight_, flying_.size());
        } else {
          umockdev_ioctl_data_unref(urb_data);
          umockdev_ioctl_client_complete(client, -1, EINVAL);
          return TRUE;
        }
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
      }
      case USBDEVFS_REAPURB:
      case USBDEVFS_REAPURBNDELAY: {
        UMockdevIoctlData* done = nullptr;
        if (!discarded_.empty()) {
          done = discarded_.front();
          discarded_.pop_front();
          urbOf(done)->status = -ENOENT;
          urbOf(done)->actual_length = 0;
        } else if (!ready_.empty()) {
          done = ready_.front();
          ready_.pop_front();
        } else if (unplugged_ && !flying_.empty()) {
          done = flying_.front();
          flying_.pop_front();
          urbOf(done)->status = -ESHUTDOWN;
          urbOf(done)->actual_length = 0;
        } else if (unplugged_) {
          umockdev_ioctl_client_complete(client, -1, ENODEV);
          return TRUE;
        } else if (!flying_.empty() && !out_.empty()) {
          done = flying_.front();
          flying_.pop_front();
          usbdevfs_urb* urb = urbOf(done);
          std::size_t n = std::min<std::size_t>({out_.size(), static_cast<std::size_t>(urb->buffer_length), 500});
          std::vector<std::uint8_t> chunk(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(n));
          out_.erase(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(n));
          writeBuffer(done, chunk.data(), n, 0);
          urb->status = 0;
          urb->actual_length = static_cast<int>(n);
        }
        if (!done) {
          umockdev_ioctl_client_complete(client, -1, EAGAIN);
          return TRUE;
        }
        reapInto(client, done);
        umockdev_ioctl_data_unref(done);
        return TRUE;
      }
      case USBDEVFS_DISCARDURB: {
        gulong addr = reinterpret_cast<gulong>(*reinterpret_cast<void**>(arg->data));
        for (auto it = flying_.begin(); it != flying_.end(); ++it)
          if ((*it)->client_addr == addr) {
            discarded_.push_back(*it);
            flying_.erase(it);
            umockdev_ioctl_client_complete(client, 0, 0);
            return TRUE;
          }
        umockdev_ioctl_client_complete(client, -1, EINVAL);
        return TRUE;
      }
      default:
        return FALSE;
    }
  }

  // Writes into the URB's buffer in the client (same address space) and into umockdev's copy.
  static void writeBuffer(UMockdevIoctlData* urb_data, const std::uint8_t* p, std::size_t n, std::size_t at) {
    usbdevfs_urb* urb = urbOf(urb_data);
    std::memcpy(static_cast<std::uint8_t*>(urb->buffer) + at, p, n);
  }

  // GET_DESCRIPTOR(string): language list, or the UTF-16LE serial number for string 3.
  void answerControl(UMockdevIoctlData* urb_data) {
    usbdevfs_urb* urb = urbOf(urb_data);
    const std::uint8_t* setup = static_cast<const std::uint8_t*>(urb->buffer);
    std::vector<std::uint8_t> reply;
    if (setup[0] == 0x80 && setup[1] == 6 && setup[3] == 3) {
      if (setup[2] == 0) {
        reply = {4, 3, 0x09, 0x04};
      } else if (setup[2] == 3) {
        reply = {static_cast<std::uint8_t>(2 + 2 * serial_.size()), 3};
        for (char c : serial_) reply.insert(reply.end(), {static_cast<std::uint8_t>(c), 0});
      }
    }
    std::size_t want = static_cast<std::size_t>(setup[6] | (setup[7] << 8));
    std::size_t n = std::min(want, reply.size());
    if (reply.empty()) {
      urb->status = -EPIPE;  // stall: unsupported request
      urb->actual_length = 0;
      return;
    }
    writeBuffer(urb_data, reply.data(), n, 8);
    urb->status = 0;
    urb->actual_length = static_cast<int>(n);
  }

  UMockdevTestbed* testbed_;
  int bus_;
  std::string serial_;
  UMockdevIoctlBase* handler_;
  std::mutex mutex_;
  std::deque<UMockdevIoctlData*> flying_, ready_, discarded_;
  std::deque<std::uint8_t> out_;
  std::size_t max_in_flight_ = 0;
  bool unplugged_ = false;
  bool claimed_ = false;
};


}  // namespace emalive::test
