// request_realtime_sampling: the calling thread gets SCHED_FIFO when the
// process may have it, and otherwise stays as it was with a note saying why.
#include "ats/station/run/deadline.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

namespace ats::station {
namespace realtime_sampling_test {

struct Policy {
  int policy = -1;
  int priority = -1;
};

Policy policy_of_this_thread() {
  Policy p;
  sched_param sp{};
  if (::pthread_getschedparam(::pthread_self(), &p.policy, &sp) == 0) p.priority = sp.sched_priority;
  return p;
}

TEST(RealtimeSampling, TheThreadRunsFifoWhenGrantedAndUnchangedWhenNot) {
  // A thread of its own: the test runner's thread keeps its policy.
  RealtimeGrant g;
  Policy before, after;
  std::thread t([&] {
    before = policy_of_this_thread();
    g = request_realtime_sampling(7);
    after = policy_of_this_thread();
  });
  t.join();
  if (g.fifo) {
    EXPECT_EQ(after.policy, SCHED_FIFO);
    EXPECT_EQ(after.priority, 7);
    EXPECT_EQ(g.priority, 7);
    EXPECT_NE(g.note.find("SCHED_FIFO priority 7"), std::string::npos) << g.note;
  } else {
    EXPECT_EQ(after.policy, before.policy);
    EXPECT_EQ(g.priority, 0);
    EXPECT_NE(g.note.find("no real-time priority"), std::string::npos) << g.note;
  }
}

TEST(RealtimeSampling, AnUnprivilegedProcessIsToldWhyNot) {
  // A child without the right to real-time priority: RLIMIT_RTPRIO 0 and, when
  // the test runs as root, the uid of nobody (root ignores the limit).
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const rlimit none{0, 0};
    ::setrlimit(RLIMIT_RTPRIO, &none);
    if (::getuid() == 0 && ::setuid(65534) != 0) ::_exit(3);
    const RealtimeGrant g = request_realtime_sampling(10);
    const bool said = g.note.find("no real-time priority") != std::string::npos &&
                      g.note.find("ulimit -r") != std::string::npos;
    ::_exit(g.fifo ? 1 : (said && ::sched_getscheduler(0) == SCHED_OTHER ? 0 : 2));
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: granted FIFO anyway, 2: no explanation, 3: could not drop root";
}

TEST(RealtimeSampling, ThePriorityIsClampedToTheFifoRange) {
  RealtimeGrant g;
  std::thread t([&] { g = request_realtime_sampling(500); });
  t.join();
  if (g.fifo) EXPECT_EQ(g.priority, 99);
  else EXPECT_EQ(g.priority, 0);
}

}  // namespace realtime_sampling_test
}  // namespace ats::station
