#pragma once
// The simulated Carstens cs5recorder behind `emalive fake-device --protocol cs5`
// (FakeDeviceServer, drivers/fake/fake_device_server.hpp). It plays a FrameSource into a
// Cs5SampleStore (the latest sample as a snapshot) and serves any number of clients from one
// Asio thread. On connect it sends `200 Welcome`; each command is one line (LF, an optional CR;
// surrounding blanks and case ignored; empty lines ignored):
//
//   data         the binary snapshot of the latest sample in the layout (all zeros before the
//                first sample when the layout is fixed; with the layout still to be chosen from
//                the first frame, the answer waits for that frame)
//   simplestart  toggles sweep recording (bit 31 of the counter word); `200 Ok`. A recording
//                that starts counts the sweep number up (it stays fixed otherwise; 0 at start)
//   click        arms a sweep (as sprepare); `200 Ok`.   go: starts one (as sstart); `200 Ok`
//   sprepare     `200-rsPreparing` `200 rsPrepared` then an empty payload (`.`); while
//                recording: `409 rsRecording: a sweep is being recorded` + `.`
//   sstart       starts recording: `200 Ok`, payload `sweep N`, `.`; if already recording:
//                `409 rsRecording: already recording` + `.`
//   sstop        stops recording: `200 Ok`, payload `sweep N`, `.`; if not recording:
//                `409 rsOff: not recording` + `.`
//   exit         `200 Bye`, then this connection is closed (the server goes on)
//   other        `500 unknown command 'X'`; a line over 4096 bytes: `500 line too long`, closed
//
// The sprepare/sstart/sstop/exit replies follow Opti-Speech 2's reading of the grammar (status
// lines `NNN-`... `NNN text`, a payload ended by `.`); the codes 409 and 500 are ours.
//
// Faults (FakeDeviceFaults; "every_s" ones due once per that many played frames, each applied to
// the next `data` poll of any client, one per poll): stall (that answer waits stall_ms),
// drop_connection (the poll's connection is closed, no answer), truncate (half the reply, then
// close), oversize (the reply + 16 bytes, one write), wrong_size (three quarters of the reply,
// connection kept: the client's reply timeout ends it), counter_repeat (the poll gets the sample
// this connection was sent last, again); counter_jump and missing_tool_p change the played
// sample itself (see Cs5SampleStore).
//
// Stats count what was served: frames_sent = replies carrying a sample whose counter no earlier
// reply carried (for one client, the frames it must deliver); repeats = injected repeats only.
#include <asio/io_context.hpp>
#include <asio/ip/tcp.hpp>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/cs5/cs5_sample_store.hpp"
#include "drivers/fake/fake_device_server.hpp"

namespace emalive::drivers {

class Cs5FakeDevice : public FakeDeviceServer {
 public:
  // Binds and listens (throws std::runtime_error naming the address, or an unknown
  // device_layout). Takes the source, not started.
  Cs5FakeDevice(std::unique_ptr<FrameSource> source, FakeDeviceOptions options);
  ~Cs5FakeDevice() override;

  std::uint16_t port() const override { return port_; }
  void start() override;
  void stop() override;
  FakeDeviceStats stats() const override;
  bool finished() const override { return source_->finished(); }

 private:
  struct Connection;
  using ConnectionPtr = std::shared_ptr<Connection>;

  void startAccept();
  // Starts the played source (once).
  void startSource();
  void startRead(const ConnectionPtr& c);
  void processLines(const ConnectionPtr& c);
  void runCommand(const ConnectionPtr& c, const std::string& line);
  void answerData(const ConnectionPtr& c);
  void onFirstSample();
  void startRecording();
  void write(const ConnectionPtr& c, std::string bytes, bool close_after = false);
  void startWrite(const ConnectionPtr& c);
  void close(const ConnectionPtr& c);
  void shutdownAll();
  template <class F>
  void count(F&& f) {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    f(stats_);
  }

  FakeDeviceOptions options_;
  std::unique_ptr<Cs5SampleStore> store_;
  std::unique_ptr<FrameSource> source_;  // after store_: destroyed (stopped) first
  asio::io_context io_;
  asio::ip::tcp::acceptor acceptor_;
  std::uint16_t port_ = 0;
  std::thread thread_;
  bool started_ = false, stopped_ = false;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> source_started_{false};
  // Network thread only.
  std::vector<ConnectionPtr> connections_;
  bool recording_ = false, prepared_ = false;
  std::uint32_t sweep_number_ = 0;
  bool served_any_ = false;
  std::uint32_t max_served_counter_ = 0;
  mutable std::mutex stats_mutex_;
  FakeDeviceStats stats_;  // the network side's counts (the played side's are the store's)
};

}  // namespace emalive::drivers
