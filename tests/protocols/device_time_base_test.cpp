#include "protocols/device_time_base.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace protocols;

namespace {

/// Two devices and a host. `world(h)` is the devices' common time at host instant h (the
/// emulator's physics clock, or real time on a bench); each device's clock runs at its own rate
/// against that time. The host queries the table, then the IMU, every `period_s`.
struct TwoClocks {
  double imu_rate = 1.0 + 150e-6, imu_offset_s = 12.0;
  double table_rate = 1.0 - 250e-6, table_offset_s = 3.0;
  std::function<double(double)> world = [](double h) { return h; };
  std::int64_t imu_ticks(double h) const {
    return std::llround((imu_offset_s + imu_rate * world(h)) * 1e6);
  }
  std::int64_t table_ticks(double h) const {
    return std::llround((table_offset_s + table_rate * world(h)) * 1e6);
  }
  double imu_s_at_world(double w) const { return imu_offset_s + imu_rate * w; }
  double table_s_at_world(double w) const { return table_offset_s + table_rate * w; }
};

struct Replies {
  std::vector<ClockPair> imu, table;
};

/// Round trips of 0.3-3 ms with asymmetric legs; `spike` of the queries (1 in 4) are delayed by
/// up to 40 ms on one leg, as a host that was busy when the reply came in.
Replies query(const TwoClocks& c, double duration_s, double period_s, unsigned seed,
              double spike_s = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> leg(0.15e-3, 1.5e-3), late(0.0, 1.0);
  Replies r;
  for (double h = 0.0; h < duration_s; h += period_s) {
    for (int dev = 0; dev < 2; ++dev) {
      const double send = h + dev * 0.2e-3;
      const double stamp = send + leg(rng);
      double recv = stamp + leg(rng);
      if (spike_s > 0 && late(rng) < 0.25) recv += spike_s * late(rng);
      const auto ticks = dev == 0 ? c.table_ticks(stamp) : c.imu_ticks(stamp);
      (dev == 0 ? r.table : r.imu).push_back({send, recv, ticks});
    }
  }
  return r;
}

}  // namespace

TEST(DeviceTimeBase, TiesTheImuClockToTheTableClockThroughNearSimultaneousPairs) {
  // GIVEN two devices 400 ppm apart, queried together once a second for 60 s with 0.3-3 ms
  // round trips and a quarter of the replies read up to 40 ms late
  const TwoClocks c;
  const Replies r = query(c, 60.0, 1.0, 7, 0.040);
  const DeviceTimeBase tb = fit_device_time_base(r.imu, r.table, TimeReference::kTableController);
  // THEN the IMU -> table map has the rate ratio to 20 ppm and each instant to 0.6 ms: a point's
  // error is the difference of two midpoint errors (each uniform over +-0.675 ms), sigma about
  // 0.55 ms; 16 points spread over 60 s (sigma_x 17 s) fix the slope to 0.55 / (4 x 17) = 8 ppm
  // and the line's ends to about 0.25 ms; the bounds are near 3 sigma. (The 400 ppm between the
  // two clocks would be 24 ms over the run.)
  const double ratio = c.table_rate / c.imu_rate;
  EXPECT_NEAR(tb.imu_to_table.rate, ratio, 20e-6);
  EXPECT_GT(tb.matched_pairs, 50u);
  for (double w : {0.0, 30.0, 60.0})
    EXPECT_NEAR(tb.imu_to_table(c.imu_s_at_world(w)), c.table_s_at_world(w), 0.6e-3)
        << "at " << w << " s";
  // AND the late replies did not enter the fits: the points kept lie on the line to well under
  // the 40 ms a late reply is off by
  EXPECT_LT(tb.imu_to_table.residual_s, 1e-3);
  EXPECT_LT(tb.table_to_host.residual_s, 1e-3);
  // AND each device's rate against the host is right to 20 ppm (one clock's jitter only)
  EXPECT_NEAR(tb.table_to_host.rate, 1.0 / c.table_rate, 20e-6);
  EXPECT_NEAR(tb.imu_to_host.rate, 1.0 / c.imu_rate, 20e-6);
}

TEST(DeviceTimeBase, AnEmulatorThatRunsAtAVaryingPaceLeavesTheDeviceToDeviceMapExact) {
  // GIVEN both devices in one emulator whose pace against the host wanders between 0.6 and 1.0
  // (a loaded machine): the world clock is a non-linear function of host time
  TwoClocks c;
  c.imu_rate = c.table_rate = 1.0;
  c.world = [](double h) { return 0.8 * h + 0.2 * std::sin(h / 3.0) * 3.0; };  // pace 0.8 +- 0.2
  const Replies r = query(c, 30.0, 1.0, 11, 0.020);
  const DeviceTimeBase tb = fit_device_time_base(r.imu, r.table, TimeReference::kTableController);
  // THEN the IMU's stamps map onto the table's clock to within a pair's uncertainty (< 1 ms at
  // any pace), and the recording's seconds are the emulated ones: 30 s of host time at a mean
  // pace near 0.8 are not stretched to the host's length. (The rate to 60 ppm: points within
  // about +-1 ms over a 30 s span; 60 ppm over the run is 1.8 ms.)
  EXPECT_NEAR(tb.imu_to_table.rate, 1.0, 60e-6);
  for (double h : {1.0, 10.0, 20.0, 29.0}) {
    const double w = c.world(h);
    EXPECT_NEAR(tb.of_imu_ticks(c.imu_ticks(h)), c.table_s_at_world(w), 1e-3)
        << "host " << h << " s";
  }
  // AND the map through the host, which the recording used to take, is off by far more: a
  // straight line cannot follow the pace, and composed_rms_s says by how much
  EXPECT_GT(tb.composed_rms_s, 20e-3);
  EXPECT_GT(std::abs(tb.table_to_host.rate - 1.0), 0.05);
}

TEST(DeviceTimeBase, OnTheHostReferenceTheRecordingRunsInHostSecondsCorrectingAResonator) {
  // GIVEN a bench whose table controller's resonator runs 0.4 % fast and whose IMU streamer's
  // runs 0.3 % slow (an Uno's ceramic resonator is specified to +-0.5 %)
  TwoClocks c;
  c.table_rate = 1.004;
  c.imu_rate = 0.997;
  const Replies r = query(c, 20.0, 1.0, 5);
  const DeviceTimeBase tb = fit_device_time_base(r.imu, r.table, TimeReference::kHost);
  // THEN 10 s of the IMU's stamps are 10 s of the recording (to 50 ppm), not 9.97 s
  const double a = tb.of_imu_ticks(c.imu_ticks(5.0)), b = tb.of_imu_ticks(c.imu_ticks(15.0));
  EXPECT_NEAR(b - a, 10.0, 10.0 * 50e-6);
  // AND a table stamp lands where the same instant of the IMU does (to half a millisecond)
  EXPECT_NEAR(tb.of_table_ticks(c.table_ticks(12.0)), tb.of_imu_ticks(c.imu_ticks(12.0)), 0.5e-3);
  // AND a host instant too
  EXPECT_NEAR(tb.of_host_s(12.0), tb.of_imu_ticks(c.imu_ticks(12.0)), 1.0e-3);
}

TEST(DeviceTimeBase, WithoutSimultaneousQueriesItComposesThroughTheHostAndSaysSo) {
  // GIVEN IMU replies 0.5 s away from every table reply
  const TwoClocks c;
  Replies r = query(c, 20.0, 1.0, 3);
  for (auto& p : r.imu) {
    const double shift = 0.5;
    p.ticks += std::llround(shift * c.imu_rate * 1e6);
    p.host_send_s += shift;
    p.host_recv_s += shift;
  }
  const DeviceTimeBase tb = fit_device_time_base(r.imu, r.table, TimeReference::kTableController);
  // THEN no pair was matched, and the map is the composition (right to the host's jitter)
  EXPECT_EQ(tb.matched_pairs, 0u);
  EXPECT_EQ(tb.imu_to_table.points, 0u);
  EXPECT_NEAR(tb.imu_to_table(c.imu_s_at_world(10.0)), c.table_s_at_world(10.0), 1.5e-3);
}

TEST(DeviceTimeBase, RefusesADeviceWithoutAReply) {
  const TwoClocks c;
  const Replies r = query(c, 5.0, 1.0, 1);
  EXPECT_THROW(fit_device_time_base({}, r.table, TimeReference::kHost), std::invalid_argument);
  EXPECT_THROW(fit_device_time_base(r.imu, {}, TimeReference::kHost), std::invalid_argument);
  // one reply each: rate 1 through it, no division by a zero span
  const std::vector<ClockPair> one_i{r.imu.front()}, one_t{r.table.front()};
  const DeviceTimeBase tb = fit_device_time_base(one_i, one_t, TimeReference::kHost);
  EXPECT_DOUBLE_EQ(tb.imu_to_table.rate, 1.0);
  EXPECT_TRUE(std::isfinite(tb.of_imu_ticks(r.imu.front().ticks)));
}
