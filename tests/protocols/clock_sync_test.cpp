#include "protocols/clock_sync.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace protocols;

TEST(TickUnwrapper, ExtendsAWrappingCounterBothWays) {
  TickUnwrapper u;
  EXPECT_EQ(u.unwrap(0xFFFFFF00u), 0xFFFFFF00ll);
  EXPECT_EQ(u.unwrap(0x00000100u), 0x100000100ll);
  EXPECT_EQ(u.unwrap_near(0xFFFFFFF0u), 0xFFFFFFF0ll);  // a late stamp from before the wrap
  EXPECT_EQ(u.unwrap(0x7FFF0000u), 0x17FFF0000ll);      // forward by less than half a wrap
}

TEST(ClockSync, RecoversOffsetAnd50PpmDriftAcrossAWrapDespiteRoundTripJitter) {
  // GIVEN a device clock running 50 ppm fast that wraps during the run, and round trips of
  // 0.3-3 ms with asymmetric delays (the jitter a USB-serial link shows)
  const double drift = 50e-6, dev0_s = 4294.0;  // device seconds at host 0: wraps at 4294.967 s
  auto device_ticks = [&](double host_s) {
    const double dev_us = (dev0_s + host_s * (1.0 + drift)) * 1e6;
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(dev_us)) &
                                      0xFFFFFFFFull);
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> up(0.15e-3, 1.5e-3), down(0.15e-3, 1.5e-3);
  ClockSync cs;
  for (int i = 0; i < 32; ++i) {
    const double send = 0.5 * i;  // a query every 0.5 s for 16 s
    const double stamp = send + up(rng);
    cs.add(send, stamp + down(rng), device_ticks(stamp));
  }
  const auto f = cs.fit();
  ASSERT_TRUE(f.has_value());
  // THEN the drift is within 40 ppm: the midpoint error of a pair is (down - up) / 2, uniform
  // over +-0.675 ms (sigma 0.39 ms), about 0.23 ms for the 12 lowest-RTT pairs; a slope fitted
  // to 12 points spread over ~16 s (sigma_x ~4.6 s) has sigma 0.23 ms / (sqrt(12) x 4.6 s) =
  // 14 ppm; 40 ppm is about 3 sigma
  EXPECT_NEAR(f->drift, 1.0 / (1.0 + drift) - 1.0, 40e-6);
  // and a stamp after the wrap maps to its host time within the half round trip (1.5 ms)
  const double host_probe = 15.9;
  EXPECT_NEAR(cs.to_host_s(device_ticks(host_probe)), host_probe, 1.5e-3);
  EXPECT_GT(f->residual_s, 0.0);
  EXPECT_LT(f->residual_s, 1.5e-3);
}

TEST(ClockSync, PrefersTheLowestRoundTripPairs) {
  ClockSync cs;
  // symmetric 0.2 ms trips except some slow replies stamped right after sending (a 20 ms
  // delay on the way back), which would bias a fit over every pair by 10 ms
  for (int i = 0; i < 30; ++i) {
    const double send = 0.1 * i;
    const bool slow = i % 3 == 0;
    const double stamp = send + 0.1e-3;
    cs.add(send, slow ? send + 20e-3 : send + 0.2e-3,
           static_cast<std::uint32_t>(std::llround(stamp * 1e6) + 1000000));
  }
  EXPECT_NEAR(cs.to_host_s(1000000u + 1500000u), 1.5, 50e-6);
}

TEST(ClockSync, ASinglePairGivesAnOffsetAndNoDrift) {
  ClockSync cs;
  EXPECT_FALSE(cs.fit().has_value());
  cs.add(10.0, 10.002, 5000000);
  const auto f = cs.fit();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->drift, 0.0);
  EXPECT_NEAR(cs.to_host_s(6000000), 11.001, 1e-9);
}
