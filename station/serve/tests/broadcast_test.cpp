// Server-Sent Events queues: a snapshot first, frames in order, a slow reader cut off.
#include "ats/station/serve/broadcast.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

namespace ats::station::serve {
namespace broadcast_test {

using std::chrono::milliseconds;

TEST(Broadcast, AFrameIsOneEventWithItsJsonOnOneLine) {
  EXPECT_EQ(sse_frame("progress", {{"a", 1}, {"t", "x\ny"}}), "event: progress\ndata: {\"a\":1,\"t\":\"x\\ny\"}\n\n");
  EXPECT_EQ(sse_frame("rows", {{"v", NAN}}), "event: rows\ndata: {\"v\":null}\n\n");
}

TEST(Broadcast, ASubscriberGetsItsSnapshotThenEveryFrameInOrder) {
  Broadcast b;
  auto s = b.subscribe("snapshot");
  b.publish("one");
  b.publish("two");
  auto got = s->wait(milliseconds(10));
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, (std::vector<std::string>{"snapshot", "one", "two"}));
  auto none = s->wait(milliseconds(10));
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->empty());  // a timeout: keep the connection, send a keep-alive
}

TEST(Broadcast, AWaitingReaderWakesForANewFrame) {
  Broadcast b;
  auto s = b.subscribe("snap");
  (void)s->wait(milliseconds(1));
  std::thread writer([&] {
    std::this_thread::sleep_for(milliseconds(20));
    b.publish("late");
  });
  auto got = s->wait(milliseconds(5000));
  writer.join();
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, std::vector<std::string>{"late"});
}

TEST(Broadcast, AReaderTooSlowIsClosedAndForgotten) {
  Broadcast b(3);
  auto slow = b.subscribe("snap");
  for (int i = 0; i < 5; ++i) b.publish("f");
  EXPECT_TRUE(slow->closed());
  EXPECT_FALSE(slow->wait(milliseconds(1)).has_value());
  b.publish("g");
  EXPECT_EQ(b.subscribers(), 0u);
}

TEST(Broadcast, CloseAllEndsEveryConnectionAfterWhatIsQueued) {
  Broadcast b;
  auto s = b.subscribe("snap");
  b.publish("last");
  b.close_all();
  auto got = s->wait(milliseconds(1));
  ASSERT_TRUE(got);
  EXPECT_EQ(got->size(), 2u);
  EXPECT_FALSE(s->wait(milliseconds(1)).has_value());
}

}  // namespace broadcast_test
}  // namespace ats::station::serve
