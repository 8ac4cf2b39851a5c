#pragma once
// A hard timeout for one test: if the test is still running after `limit_s`, the whole test
// process ends with a message naming it (a hang must fail, never block CI). The rig commands
// a test starts run under `timeout -s KILL` as well (see fault tests), so no child outlives it.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

namespace rig_test {

class Watchdog {
 public:
  explicit Watchdog(double limit_s)
      : thread_([this, limit_s] {
          std::unique_lock lock(mu_);
          if (!cv_.wait_for(lock, std::chrono::duration<double>(limit_s),
                            [this] { return done_; })) {
            const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
            std::fprintf(
                stderr,
                "watchdog: %s.%s still running after %.0f s: a wait without a timeout; aborting\n",
                t ? t->test_suite_name() : "?", t ? t->name() : "?", limit_s);
            std::fflush(stderr);
            std::_Exit(124);
          }
        }) {}
  ~Watchdog() {
    {
      std::lock_guard lock(mu_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace rig_test
