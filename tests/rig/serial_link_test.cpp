// The serial link against fake devices on pty pairs (tests/support/fake_rig_device.h): the
// handshake, version refusals, retransmissions, duplicates, a dead link, the clock map and a
// whole scenario on the serial rig.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <thread>

#include "protocols/command_line.h"
#include "rig/serial/device_link.h"
#include "rig/serial/raw_capture.h"
#include "rig/serial/serial_rig.h"
#include "rig/serial/table_driver.h"
#include "support/fake_rig_device.h"
#include "support/reliability_log.h"

using namespace rig;
using namespace rig::serial;
using rig_test::FakeDevice;
using rig_test::FakeDeviceOptions;

namespace {
struct Host {
  boost::asio::io_context io;
  SteadyClock::time_point epoch = SteadyClock::now();
  DeviceLink link;
  explicit Host(const std::string& port, const std::string& role = "table")
      : link(io, port, role, epoch) {
    link.open();
  }
};

FakeDeviceOptions table_options() {
  FakeDeviceOptions o;
  o.name = "fake_table";
  return o;
}

FakeDeviceOptions imu_options() {
  FakeDeviceOptions o;
  o.kind = RIG_DEVICE_IMU;
  return o;
}

/// The serial rig's options for the two fake devices' ports.
SerialRigOptions ports_of(const FakeDevice& table, const FakeDevice& imu) {
  SerialRigOptions o;
  o.table_port = table.slave_path();
  o.imu_port = imu.slave_path();
  return o;
}

std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SerialLink, HandshakeReadsTheDeviceIdentityAndFitsItsClock) {
  FakeDevice dev(table_options());
  Host h(dev.slave_path());
  const auto& hello = h.link.handshake();
  EXPECT_EQ(hello.name, "fake_table");
  EXPECT_EQ(hello.protocol_version, RIG_PROTOCOL_VERSION);
  EXPECT_EQ(hello.fw_major, 1);
  EXPECT_EQ(hello.rx_buffer_bytes, 128);
  ASSERT_TRUE(h.link.clock().fit().has_value());
  EXPECT_EQ(h.link.clock().fit()->pairs, 8u);  // the handshake's 8 CLOCK queries
  EXPECT_EQ(dev.executed("CLOCK"), 8);
  const auto st = h.link.stats();
  EXPECT_EQ(st.crc_errors, 0u);
  EXPECT_EQ(st.lost, 0u);
  EXPECT_EQ(st.retransmissions, 0u);
  EXPECT_EQ(st.frames, 2u + 2u * 8u);  // ACK + HELLO, then ACK + CLOCK per query
}

TEST(SerialLink, RefusesANewerMajorNamingBothVersionsAndTheFirmware) {
  auto o = table_options();
  o.protocol_version = 0x0200;
  FakeDevice dev(o);
  Host h(dev.slave_path());
  const std::string msg = what_of([&] { h.link.handshake(); });
  EXPECT_NE(msg.find("protocol 2.0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("protocol 1.0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("fake_table"), std::string::npos) << msg;
  EXPECT_NE(msg.find(dev.slave_path()), std::string::npos) << msg;
}

TEST(SerialLink, AnOlderFirmwareAnswersVersionAndTheMessageNamesBoth) {
  auto o = table_options();
  o.protocol_version = 0x0009;
  FakeDevice dev(o);
  Host h(dev.slave_path());
  const std::string msg = what_of([&] { h.link.handshake(); });
  EXPECT_NE(msg.find("ACK VERSION"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.9"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1.0"), std::string::npos) << msg;
}

TEST(SerialLink, NoDeviceGivesUpAfterTheHelloTimeoutNamingThePort) {
  auto o = table_options();
  o.answer_hello = false;
  FakeDevice dev(o);
  LinkSettings s;
  s.hello_timeout_s = 0.6;
  boost::asio::io_context io;
  DeviceLink link(io, dev.slave_path(), "table", SteadyClock::now(), s);
  link.open();
  const auto t0 = SteadyClock::now();
  const std::string msg = what_of([&] { link.handshake(); });
  const double waited = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  EXPECT_NE(msg.find("no HELLO reply"), std::string::npos) << msg;
  EXPECT_NE(msg.find(dev.slave_path()), std::string::npos) << msg;
  EXPECT_NEAR(waited, 0.6, 0.15);
  EXPECT_GE(dev.executed("HELLO"), 3);  // repeated every 250 ms
}

TEST(SerialLink, ALostAckIsRetransmittedAndTheLineRunsOnce) {
  auto o = table_options();
  o.drop_ack_of_line = {9};  // HELLO is 0, the handshake's CLOCKs 1-8: the first command after
  FakeDevice dev(o);
  Host h(dev.slave_path());
  h.link.handshake();
  const auto t0 = h.link.now_s();
  const auto ack = h.link.command("STATUS");
  const double took = h.link.now_s() - t0;
  EXPECT_EQ(ack.code, RIG_CODE_OK);
  EXPECT_EQ(ack.seq, 9);
  EXPECT_EQ(dev.executed("STATUS"), 1);  // the repeat got its ACK again, not a second run
  EXPECT_GE(h.link.stats().retransmissions,
            1u);  // one; a loaded host's late reply may cost another
  EXPECT_GE(h.link.stats().timeouts, 1u);
  EXPECT_GE(took, 0.1);  // waited the 100 ms ACK timeout
  EXPECT_LT(took, 0.7);
}

TEST(SerialLink, ACorruptedFrameIsCountedAndItsLineRetransmitted) {
  auto o = table_options();
  o.corrupt_frame = {18};  // frames 0-1 HELLO, 2-17 CLOCKs: 18 is the first command's ACK
  FakeDevice dev(o);
  Host h(dev.slave_path());
  h.link.handshake();
  const auto ack = h.link.command("STATUS");
  EXPECT_EQ(ack.code, RIG_CODE_OK);
  const auto st = h.link.stats();
  EXPECT_EQ(st.crc_errors, 1u);
  EXPECT_EQ(st.retransmissions, 1u);
  EXPECT_EQ(dev.executed("STATUS"), 1);
  // the STATUS frame of the first run arrived; the repeated ACK is the next frame: no gap
  EXPECT_EQ(st.lost, 1u);  // the corrupted ACK itself: its SEQ never arrived
}

TEST(TableDriver, AStatusBeforeAScheduledStartDoesNotCompleteTheMotion) {
  // GIVEN a controller that schedules (table_controller 1.2), a MOVE scheduled 0.6 s ahead, and
  // a frame lost on the line while it waits: the driver asks for STATUS, and the controller,
  // IDLE with the motion pending, answers before the start
  auto o = table_options();
  o.name = "table_controller";
  o.corrupt_frame_after_scheduled_move = true;
  FakeDevice dev(o);
  Host h(dev.slave_path());
  h.link.handshake();
  AxisMechanics ax;
  ax.steps_per_unit = 100000.0;  // limits: 20000 steps/s, 100000 steps/s^2
  TableDriver d(h.link, {ax});
  d.configure();
  ASSERT_TRUE(d.can_schedule());
  const auto device_now = h.link.clock().latest_device_s();
  ASSERT_TRUE(device_now.has_value());
  const double start_s = *device_now + 0.6;
  // WHEN a 2000-step move is scheduled and waited for
  const auto seq = d.move(0, 2000, 20000, 100000, start_s);
  const auto reports = d.wait_done({seq}, 0.6 + 0.2);
  // THEN the STATUS path ran (a frame was lost), but the motion completed from its own events:
  // all its steps, started at the scheduled time
  ASSERT_EQ(reports.size(), 1u);
  const MotionReport& r = reports[0];
  EXPECT_GE(h.link.stats().lost, 1u);
  EXPECT_GE(dev.realtime_count(RIG_RT_STATUS), 1);
  EXPECT_FALSE(r.from_status);
  EXPECT_EQ(d.events_recovered(), 0);
  ASSERT_TRUE(r.done.has_value() && r.start.has_value());
  EXPECT_EQ(r.done->step_count, 2000u);
  EXPECT_EQ(r.done->position_steps, 2000);
  const auto start_us = static_cast<std::uint32_t>(std::llround(start_s * 1e6) & 0xFFFFFFFFll);
  EXPECT_GE(static_cast<std::int32_t>(r.start->t_us - start_us), 0);
}

TEST(SerialLink, ClockMapRecoversAFakeOffsetAnd50PpmDriftAcrossTheWrap) {
  auto o = table_options();
  o.clock_offset_s = 4294.5;  // the 32-bit microsecond counter wraps 0.47 s into the test
  o.clock_drift = 50e-6;
  FakeDevice dev(o);
  Host h(dev.slave_path());
  h.link.handshake();
  // GIVEN 1.5 s of CLOCK queries every 50 ms
  const double end = h.link.now_s() + 1.5;
  while (h.link.now_s() < end) {
    h.link.command("CLOCK");
    h.link.run_until([] { return false; }, h.link.now_s() + 0.05);
  }
  const auto f = h.link.clock().fit();
  ASSERT_TRUE(f.has_value());
  // THEN a device time maps to the host time it was taken at within half the smallest round
  // trip plus the fit's residual (the midpoint of a round trip is within RTT/2 of the stamp)
  const auto now = SteadyClock::now();
  const double dev_s = dev.device_s(now);
  const auto ticks = static_cast<std::uint32_t>(
      static_cast<std::uint64_t>(std::llround(dev_s * 1e6)) & 0xFFFFFFFFull);
  const double host_s = std::chrono::duration<double>(now - h.epoch).count();
  const double bound = 0.5e-3 + f->min_rtt_s + 3 * f->residual_s;
  EXPECT_NEAR(h.link.clock().to_host_s(ticks), host_s, bound);
  // and the drift: host seconds per device second is 1/(1 + 50e-6). Each fitted midpoint is
  // within half its round trip of the stamp; with the lowest-RTT pairs (~0.12-0.3 ms on a pty)
  // in two groups 1.5 s apart at worst, the slope errs by (2 x 0.15 ms) / 1.5 s = 200 ppm plus
  // the round trips' growth under load: the bound is 2 x max(0.15 ms, min RTT) / 1.5 s + 50 ppm
  const double bound_ppm = 2.0 * std::max(0.15e-3, f->min_rtt_s) / 1.5 * 1e6 + 50.0;
  EXPECT_NEAR(f->drift * 1e6, -50.0, bound_ppm)
      << "residual " << f->residual_s * 1e6 << " us, min RTT " << f->min_rtt_s * 1e6 << " us";
  EXPECT_LT(bound_ppm, 1000.0);  // a scatter beyond 0.4 ms would make the check meaningless
  EXPECT_LT(f->residual_s, 1e-3);
}

TEST(SerialRigBackend, RefusesATiltStepBeforeAnythingMoves) {
  scenario::Scenario s;
  s.tables.linear.present = true;
  s.steps.push_back({"rest", scenario::RestStep{1.0}, {"t.yaml", 7, 3}});
  s.steps.push_back({"wedge", scenario::TiltStep{0.3, 0.0}, {"t.yaml", 9, 3}});
  const std::string msg = what_of([&] { SerialRig::check_scenario(s, default_rig_config(s)); });
  EXPECT_NE(msg.find("t.yaml:9:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tilt is not supported"), std::string::npos) << msg;
}

namespace {
scenario::Scenario short_move() {
  scenario::Scenario s;
  s.name = "serial_fake";
  s.tables.linear.present = true;
  s.steps.push_back({"rest", scenario::RestStep{0.4}, {}});
  scenario::MoveStep m;
  m.distance_m = 0.05;
  m.speed_mps = 0.2;
  m.accel_mps2 = 1.0;
  m.profile = kinematics::ProfileShape::kTrapezoidal;
  s.steps.push_back({"X+", m, {}});
  s.steps.push_back({"rest", scenario::RestStep{0.3}, {}});
  return s;
}
}  // namespace

TEST(SerialRigBackend, RunsAScenarioOnFakeDevicesIntoARecordingWithLinkStatistics) {
  auto to = table_options();
  to.clock_offset_s = 100.0;
  to.clock_drift = 30e-6;
  FakeDevice table(to);
  FakeDeviceOptions io;
  io.kind = RIG_DEVICE_IMU;
  io.name = "fake_imu";
  io.clock_offset_s = 5000.0;  // another clock: both are mapped to the host's
  io.clock_drift = -20e-6;
  FakeDevice imu(io);
  SerialRigOptions o;
  o.table_port = table.slave_path();
  o.imu_port = imu.slave_path();
  SerialRig rig(o);
  const auto sc = short_move();
  const RunRecording r = rig.execute(sc, 1);
  // the steps, on one time base starting at 0
  ASSERT_EQ(r.steps.size(), 3u);
  EXPECT_EQ(r.steps[1].kind, "move");
  const double nominal = 0.05 / 0.2 + 0.2 / 1.0;  // trapezoid: d/v + v/a
  EXPECT_NEAR(r.steps[1].end_s - r.steps[1].start_s, nominal, 0.02);
  EXPECT_NEAR(r.steps[0].end_s - r.steps[0].start_s, 0.4, 0.03);
  EXPECT_NEAR(r.steps[1].executed.at("distance_m"), 0.05, 1.0 / 80000.0);
  // IMU at 500 Hz over the run, a truth sample per IMU sample
  const double span = r.data.imu.back().t_s - r.data.imu.front().t_s;
  EXPECT_NEAR(static_cast<double>(r.data.imu.size()), span * 500.0, 0.02 * span * 500.0 + 2);
  ASSERT_EQ(r.data.truth.size(), r.data.imu.size());
  EXPECT_GT(r.data.mag.size(), 0u);
  // at rest and flat, the decoded specific force is -g on body z (FRD, chip Z up)
  EXPECT_NEAR(r.data.imu[10].specific_force_b.z(), -9.80665, 0.01);
  // the truth: at rest before, the trapezoid's cruise speed in the middle, 5 cm after
  for (std::size_t k = 0; k < r.data.truth.size(); ++k) {
    const auto& m = r.data.truth[k];
    const double t = m.t_s;
    if (t < r.steps[1].start_s - 0.01) {
      EXPECT_NEAR(m.p_n.x(), 0.0, 1e-9);
    }
    if (std::abs(t - 0.5 * (r.steps[1].start_s + r.steps[1].end_s)) < 0.02) {
      EXPECT_NEAR(m.v_n.x(), 0.2, 0.01);
    }
    if (t > r.steps[1].end_s + 0.01) {
      EXPECT_NEAR(m.p_n.x(), 0.05, 1e-6);
    }
  }
  EXPECT_EQ(r.data.rest.end_s, r.steps[0].end_s);
  // link facts for the run record
  EXPECT_EQ(r.rig_info.at("table.port"), table.slave_path());
  EXPECT_EQ(r.rig_info.at("imu.firmware"), "fake_imu 1.2.3");
  EXPECT_NE(r.rig_info.at("table.link").find("crc_errors 0"), std::string::npos);
  EXPECT_NE(r.rig_info.at("imu.clock").find("drift_ppm"), std::string::npos);
  EXPECT_EQ(table.executed("MOVE"), 1);
  EXPECT_GE(table.realtime_count(RIG_RT_HEARTBEAT), 2);  // every 200 ms during the 0.45 s move
  EXPECT_EQ(table.realtime_count(RIG_RT_ESTOP), 0);
}

TEST(SerialRigBackend, ADeadTableLinkSendsEstopAndNamesThePortAndTheLastFrame) {
  auto to = table_options();
  to.silent_after_lines = 13;  // HELLO, 8 CLOCKs, CONFIG, ENABLE, STATUS... then silence
  FakeDevice table(to);
  FakeDevice imu(imu_options());
  SerialRig rig(ports_of(table, imu));
  const std::string msg = what_of([&] { rig.execute(short_move(), 1); });
  EXPECT_NE(msg.find(table.slave_path()), std::string::npos) << msg;
  EXPECT_NE(msg.find("last frame: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("no ACK after 5 retries"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ESTOP sent"), std::string::npos) << msg;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(table.realtime_count(RIG_RT_ESTOP), 1);
}

TEST(SerialRigBackend, ARawCaptureThatCannotBeWrittenStopsTheRunWithEstop) {
  FakeDevice table(table_options());
  FakeDevice imu(imu_options());
  SerialRig rig(ports_of(table, imu));
  const auto folder =
      std::filesystem::temp_directory_path() / ("rig-capture-full-" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  rig.set_run_folder(folder);
  // GIVEN the disk fills once the IMU's capture holds 6 KiB (about a quarter of a second of the
  // stream; RLIMIT_FSIZE makes the write fail as ENOSPC would, with SIGXFSZ ignored)
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit small = old;
  small.rlim_cur = 6 * 1024;
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string msg = what_of([&] { rig.execute(short_move(), 1); });
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  // THEN the run stops with that reason, and the table got its ESTOP
  EXPECT_NE(msg.find("raw capture could not be written"), std::string::npos) << msg;
  EXPECT_NE(msg.find("File too large"), std::string::npos) << msg;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_GE(table.realtime_count(RIG_RT_ESTOP), 1);
  // AND what the capture holds is still readable
  const auto cap = read_raw_capture(folder / "raw_imu.rcap");
  EXPECT_GT(cap.records.size(), 1u);
  std::filesystem::remove_all(folder);
  rig_test::record_outcome("fault", "disk full under the serial rig's raw capture", 1,
                           "run stopped with ESTOP: " + msg.substr(0, 160), !HasFailure());
}
