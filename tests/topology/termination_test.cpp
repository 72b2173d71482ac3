// TerminationCondition: each helper against its definition, combinations, and terminate() shared by copies.
#include "m2r/topology/termination.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace m2r {
namespace {

using namespace std::chrono_literals;

TEST(Termination, HelpersMeanWhatTheySay) {
  EXPECT_FALSE(TerminationCondition().eval());
  EXPECT_FALSE(TerminationCondition::never().eval());
  EXPECT_TRUE(TerminationCondition::always().eval());
  EXPECT_FALSE(TerminationCondition(TerminationCondition::Fn{}).eval());
  std::atomic<bool> flag{false};
  const TerminationCondition f = TerminationCondition::whenSet(flag);
  EXPECT_FALSE(f.eval());
  flag = true;
  EXPECT_TRUE(f.eval());
  EXPECT_TRUE(static_cast<bool>(f));
  EXPECT_TRUE(TerminationCondition::after(0s).eval());
  EXPECT_FALSE(TerminationCondition::after(1h).eval());
  EXPECT_TRUE(TerminationCondition::at(std::chrono::steady_clock::now() - 1s).eval());
  const TerminationCondition soon = TerminationCondition::after(20ms);
  EXPECT_FALSE(soon.eval());
  std::this_thread::sleep_for(40ms);
  EXPECT_TRUE(soon.eval());
}

TEST(Termination, CombinationsAreOrAndAnd) {
  const auto T = TerminationCondition::always(), F = TerminationCondition::never();
  EXPECT_TRUE((T || F).eval());
  EXPECT_TRUE((F || T).eval());
  EXPECT_FALSE((F || F).eval());
  EXPECT_TRUE((T && T).eval());
  EXPECT_FALSE((T && F).eval());
  EXPECT_FALSE((F && T).eval());
  std::atomic<bool> a{false}, b{false};
  const TerminationCondition either = TerminationCondition::whenSet(a) || TerminationCondition::whenSet(b);
  EXPECT_FALSE(either.eval());
  b = true;
  EXPECT_TRUE(either.eval());
}

TEST(Termination, TerminateIsSharedByCopiesAndSeenByOtherThreads) {
  const TerminationCondition c;
  const TerminationCondition copy = c;  // NOLINT(performance-unnecessary-copy-initialization): the point
  const TerminationCondition combined = c || TerminationCondition::never();
  std::vector<std::thread> pollers;
  std::atomic<int> saw{0};
  for (int i = 0; i < 2; ++i)
    pollers.emplace_back([&] {
      while (!combined.eval()) std::this_thread::yield();
      ++saw;
    });
  EXPECT_FALSE(copy.eval());
  c.terminate();
  for (auto& t : pollers) t.join();
  EXPECT_TRUE(copy.eval());
  EXPECT_EQ(saw, 2);
}

TEST(Termination, StatusNames) {
  EXPECT_STREQ(statusName(RunStatus::Complete), "complete");
  EXPECT_STREQ(statusName(RunStatus::Stopped), "stopped");
  EXPECT_STREQ(statusName(RunStatus::Failed), "failed");
}

}  // namespace
}  // namespace m2r
