// The bounded queue between acquisition and processing: never blocks the producer, counts drops.
#include <gtest/gtest.h>

#include <thread>

#include "server/pipeline/frame_queue.hpp"
#include "tests/drivers/driver_test_support.hpp"

namespace emalive::server {
namespace {

using std::chrono::milliseconds;

std::vector<std::uint64_t> drain(FrameQueue& q) {
  std::vector<std::uint64_t> out;
  protocol::Frame f;
  while (q.pop(f, milliseconds(0))) out.push_back(f.seq);
  return out;
}

TEST(FrameQueue, DropNewestKeepsWhatIsQueuedAndCountsTheRest) {
  FrameQueue q(4, OverflowPolicy::DropNewest);
  int accepted = 0;
  for (std::uint64_t s = 0; s < 10; ++s) accepted += q.push(test::makeFrame(s));
  EXPECT_EQ(accepted, 4);
  EXPECT_EQ(q.dropped(), 6u);
  EXPECT_EQ(q.pushed(), 4u);
  EXPECT_EQ(q.highWater(), 4u);
  EXPECT_EQ(drain(q), (std::vector<std::uint64_t>{0, 1, 2, 3}));
}

TEST(FrameQueue, DropOldestKeepsTheFreshestFrames) {
  FrameQueue q(3, OverflowPolicy::DropOldest);
  for (std::uint64_t s = 0; s < 10; ++s) q.push(test::makeFrame(s));
  EXPECT_EQ(q.dropped(), 7u);
  EXPECT_EQ(drain(q), (std::vector<std::uint64_t>{7, 8, 9}));
}

TEST(FrameQueue, PopTimesOutWhenEmptyAndCloseWakesAWaiter) {
  FrameQueue q(2, OverflowPolicy::DropNewest);
  protocol::Frame f;
  EXPECT_FALSE(q.pop(f, milliseconds(1)));
  std::thread waiter([&] { EXPECT_FALSE(q.pop(f, std::chrono::hours(1))); });
  q.close();
  waiter.join();
  EXPECT_FALSE(q.push(test::makeFrame(1)));
  EXPECT_EQ(q.dropped(), 1u);
}

TEST(FrameQueue, HandsFramesAcrossThreadsInOrder) {
  FrameQueue q(64, OverflowPolicy::DropNewest);
  const std::uint64_t n = 20000;
  std::vector<std::uint64_t> got;
  std::thread consumer([&] {
    protocol::Frame f;
    while (got.size() + q.dropped() < n)
      if (q.pop(f, milliseconds(10))) got.push_back(f.seq);
  });
  for (std::uint64_t s = 0; s < n; ++s) q.push(test::makeFrame(s));
  consumer.join();
  EXPECT_EQ(got.size() + q.dropped(), n);
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_LT(got[i - 1], got[i]);
}

}  // namespace
}  // namespace emalive::server
