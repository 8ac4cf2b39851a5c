// Faults on the sim rig (rig/sim/sim_faults.h): each fault's effect on what the host receives,
// checked against the same run without the fault (the oracle: the unfaulted recording and its
// truth), and the runs the faults end reported as the serial host reports them.
#include "rig/sim/sim_faults.h"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "protocols/frame.h"
#include "protocols/messages.h"
#include "rig/rigs/rig_factory.h"
#include "rig/runner/scenario_runner.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/sim/sim_rig.h"
#include "support/reliability_log.h"

namespace {

using rig::scenario::FaultSpec;

FaultSpec spec(const std::string& text) {
  auto f = rig::scenario::parse_fault(text);
  if (auto* e = std::get_if<std::string>(&f)) ADD_FAILURE() << *e;
  return std::get<FaultSpec>(f);
}

const rig::scenario::Scenario& short_move() {
  static const rig::scenario::Scenario sc = [] {
    auto r = rig::scenario::load_scenario_file(std::string(RIG_SOURCE_DIR) +
                                               "/scenarios/faults/short_move.yaml");
    if (!r) ADD_FAILURE() << r.errors().front().to_string();
    return r.value();
  }();
  return sc;
}

rig::RunRecording run_with(const std::vector<std::string>& faults) {
  std::vector<FaultSpec> specs;
  for (const auto& t : faults) specs.push_back(spec(t));
  rig::sim::SimRig rig(specs);
  return rig.execute(short_move(), short_move().seed);
}

/// Runs with the faults and returns the abort (fails the test when the run is not aborted).
rig::RigAbort abort_of(const std::vector<std::string>& faults) {
  try {
    run_with(faults);
  } catch (const rig::RigAbort& e) {
    return e;
  }
  ADD_FAILURE() << "the run was not aborted";
  return rig::RigAbort("none", {}, {});
}

double first_motion_s(const rig::RunRecording& r) {
  for (const auto& s : r.steps)
    if (s.kind != "rest") return s.start_s;
  return NAN;
}

std::size_t wire_bytes_imu() {
  const protocols::ImuSamplePayload p{};
  return protocols::encode_frame(protocols::frame_type_of(p), 0, protocols::encode_payload(p))
      .size();
}

TEST(SimFaults, ByteErrorsLoseTheFramesTheyHitAtTheRateTheFrameLengthGives) {
  const rig::RunRecording clean = run_with({});
  const double rate = 2e-3;
  const rig::RunRecording hit =
      run_with({fmt::format("drop,device=imu,dir=to-host,rate={}", rate)});
  // Every frame that arrived is one of the clean run's, unchanged and in order; truth stays 1:1.
  ASSERT_EQ(hit.data.truth.size(), hit.data.imu.size());
  std::size_t j = 0;
  for (const auto& s : hit.data.imu) {
    while (j < clean.data.imu.size() && clean.data.imu[j].t_s < s.t_s) ++j;
    ASSERT_LT(j, clean.data.imu.size());
    ASSERT_EQ(clean.data.imu[j].t_s, s.t_s);
    ASSERT_EQ(clean.data.imu[j].specific_force_b, s.specific_force_b);
  }
  const double n = static_cast<double>(clean.data.imu.size());
  const double lost = n - static_cast<double>(hit.data.imu.size());
  const double p = 1.0 - std::pow(1.0 - rate, static_cast<double>(wire_bytes_imu()));
  const double sigma = std::sqrt(n * p * (1.0 - p));
  EXPECT_NEAR(lost, n * p, 5.0 * sigma) << "p per frame " << p;
  EXPECT_EQ(hit.rig_info.at("imu_frames_lost"),
            fmt::format("{} of {}", static_cast<long>(lost), static_cast<long>(n)));
  EXPECT_LT(hit.data.mag.size(), clean.data.mag.size());
  rig_test::record_outcome(
      "fault", fmt::format("sim rig: drop at {} per byte on the IMU stream", rate), 1,
      fmt::format("{:.0f} of {:.0f} frames lost (expected {:.1f} +- {:.1f}); the rest unchanged",
                  lost, n, n * p, sigma),
      !HasFailure());
}

TEST(SimFaults, TheEstimatorsRunAcrossTheGapsAndTheRunIsScored) {
  rig::sim::SimRig rig({spec("corrupt,device=imu,rate=5e-3"),
                        spec("silence,device=imu,dir=to-host,at=step+1,for=0.3")});
  const auto dir = std::filesystem::temp_directory_path() / "rig_sim_faults_scored";
  std::filesystem::remove_all(dir);
  rig::runner::RunOptions opt;
  opt.results_dir = dir;
  const auto result = rig::runner::run_scenario(short_move(), rig, 0, opt);
  const auto rec = rig::record::to_json(result.record);
  EXPECT_NE(rec["outcome"], "ERROR") << rec.dump(2);
  EXPECT_TRUE(rec["algorithms"].contains("ikz_cf")) << rec.dump(2);
  EXPECT_NE(rec["rig"]["info"]["faults"].get<std::string>().find("silence"), std::string::npos);
  std::filesystem::remove_all(dir);
  rig_test::record_outcome(
      "fault", "sim rig: corrupt 5e-3 per byte and a 0.3 s IMU silence mid-move", 1,
      "run scored (" + rec["outcome"].get<std::string>() + "), faults in the record",
      !HasFailure());
}

TEST(SimFaults, AShortSilenceIsAGapOfItsLength) {
  const rig::RunRecording clean = run_with({});
  const rig::RunRecording hit = run_with({"silence,device=imu,dir=to-host,at=step+0.5,for=0.3"});
  const double t0 = first_motion_s(clean) + 0.5;
  double widest = 0.0, gap_start = 0.0;
  for (std::size_t i = 1; i < hit.data.imu.size(); ++i) {
    const double dt = hit.data.imu[i].t_s - hit.data.imu[i - 1].t_s;
    if (dt > widest) widest = dt, gap_start = hit.data.imu[i - 1].t_s;
  }
  const double period = 1.0 / short_move().imu.rate_hz;
  EXPECT_NEAR(widest, 0.3 + period, period + 1e-9);
  EXPECT_NEAR(gap_start, t0, period + 1e-9);
  EXPECT_NEAR(static_cast<double>(clean.data.imu.size() - hit.data.imu.size()), 0.3 / period, 1.0);
  rig_test::record_outcome(
      "fault", "sim rig: IMU silent for 0.3 s (under the 0.5 s stall timeout)", 1,
      fmt::format("a gap of {:.3f} s at t = {:.3f} s; the run goes on", widest, gap_start),
      !HasFailure());
}

TEST(SimFaults, ALongSilenceOrADeadImuAbortsAtTheHostsStallTimeout) {
  const double t_move = first_motion_s(run_with({}));
  for (const auto& [text, t_expected] : std::vector<std::pair<std::string, double>>{
           {"silence,device=imu,dir=to-host,at=step+0.5,for=2", t_move + 0.5 + 0.5},
           {"imu-stop,mode=nack,at=1.5", 1.5 + 0.5},
           {"imu-stop,mode=no-drdy,at=step+1", t_move + 1.0 + 0.5}}) {
    const rig::RigAbort e = abort_of({text});
    EXPECT_NEAR(e.progress.elapsed_s, t_expected, 1e-9) << text;
    EXPECT_TRUE(e.progress.safe_stop_sent);
    EXPECT_NE(std::string(e.what()).find("no IMU sample for 500 ms"), std::string::npos)
        << e.what();
    EXPECT_NE(e.progress.failed_step.find("X+ move"), std::string::npos) << e.progress.failed_step;
    EXPECT_EQ(e.progress.steps_done, 1u);
    EXPECT_NEAR(static_cast<double>(e.progress.imu_samples), t_expected * 500.0, 1.0);
    rig_test::record_outcome(
        "fault", "sim rig: " + text, 1,
        fmt::format("aborted at {:.3f} s (expected {:.3f}), tables stopped, {} in progress",
                    e.progress.elapsed_s, t_expected, e.progress.failed_step),
        !HasFailure());
  }
}

TEST(SimFaults, ALimitSwitchAbortsWhereTheTruthReachesIt) {
  const rig::RunRecording clean = run_with({});
  // The oracle: the first IMU sample whose commanded x is at or beyond 0.12 m.
  double t_cross = NAN;
  for (const auto& s : clean.data.truth)
    if (s.p_n.x() - clean.data.truth.front().p_n.x() >= 0.12) {
      t_cross = s.t_s;
      break;
    }
  ASSERT_TRUE(std::isfinite(t_cross));
  const rig::RigAbort e = abort_of({"limit,axis=0,side=max,position=0.12"});
  EXPECT_DOUBLE_EQ(e.progress.elapsed_s, t_cross);
  EXPECT_NE(std::string(e.what()).find("max limit switch of axis 0"), std::string::npos)
      << e.what();
  // A switch the motion never reaches changes nothing.
  EXPECT_EQ(run_with({"limit,axis=0,side=min,position=-0.01"}).data.imu.size(),
            clean.data.imu.size());
  rig_test::record_outcome(
      "fault", "sim rig: max limit switch at 0.12 m on a 0.2 m move", 1,
      fmt::format("aborted at {:.3f} s, the first sample at 0.12 m", e.progress.elapsed_s),
      !HasFailure());
}

TEST(SimFaults, AnUnplugOrAResetEndsTheRunWhereItHappens) {
  for (const std::string text : {"unplug,device=imu,at=step+0.3,for=1", "unplug,device=table,at=2",
                                 "reset,device=table,at=step+0.5"}) {
    const rig::RigAbort e = abort_of({text});
    EXPECT_TRUE(e.progress.safe_stop_sent);
    EXPECT_EQ(e.rig_info.at("faults"), spec(text).text());
    const bool reset = text.starts_with("reset");
    EXPECT_NE(std::string(e.what()).find(reset ? "homed again" : "port closed"), std::string::npos)
        << e.what();
    rig_test::record_outcome("fault", "sim rig: " + text, 1,
                             fmt::format("aborted at {:.3f} s: {}", e.progress.elapsed_s, e.what()),
                             !HasFailure());
  }
}

TEST(SimFaults, TheImuCrystalsOffsetCancelsInTheHostsFitAndItsJitterRemains) {
  const rig::RunRecording clean = run_with({});
  const rig::RunRecording offset = run_with({"clock,device=imu,ppm=300"});
  ASSERT_EQ(offset.data.imu.size(), clean.data.imu.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < clean.data.imu.size(); ++i)
    worst = std::max(worst, std::abs(offset.data.imu[i].t_s - clean.data.imu[i].t_s));
  EXPECT_LT(worst, 1e-9);  // a straight line fits a constant offset exactly
  const rig::RunRecording jitter = run_with({"clock,device=imu,ppm=300,jitter_ppm=200,seed=4"});
  double residual = 0.0;
  for (std::size_t i = 0; i < clean.data.imu.size(); ++i) {
    residual = std::max(residual, std::abs(jitter.data.imu[i].t_s - clean.data.imu[i].t_s));
    ASSERT_EQ(jitter.data.truth[i].t_s, jitter.data.imu[i].t_s);  // the truth at the stamped time
    if (i > 0) {
      ASSERT_GT(jitter.data.imu[i].t_s, jitter.data.imu[i - 1].t_s);
    }
  }
  // A frequency random walk of 200 ppm/sqrt(s) over T = 4 s wanders by sigma_t ~ 200e-6 T^1.5 /
  // sqrt(3)
  // (~0.9 ms); the fit takes out its mean and slope.
  const double T = clean.data.imu.back().t_s;
  const double sigma = 200e-6 * std::pow(T, 1.5) / std::sqrt(3.0);
  EXPECT_GT(residual, 1e-3 * sigma);
  EXPECT_LT(residual, 5.0 * sigma);
  EXPECT_EQ(jitter.rig_info.count("imu_clock_residual_max_s"), 1u);
  rig_test::record_outcome(
      "fault", "sim rig: IMU crystal 300 ppm, and with a 200 ppm/sqrt(s) random walk", 2,
      fmt::format("offset: stamps within {:.1e} s; jitter: residual {:.2f} ms after the host's fit",
                  worst, residual * 1e3),
      !HasFailure());
}

TEST(SimFaults, FaultsTheSimRigCannotModelAreRefusedBeforeTheRun) {
  for (const char* text : {"stall,axis=0,at=1,for=0.5", "silence,device=table,dir=to-device,at=1",
                           "clock,device=table,ppm=100", "drop,device=table,rate=1e-3",
                           "corrupt,dir=to-device,rate=1e-3", "disk,delay_ms=300"}) {
    EXPECT_FALSE(rig::sim::sim_fault_refusal(spec(text)).empty()) << text;
    rig::rigs::RigOptions o;
    o.kind = "sim";
    o.faults = {text};
    EXPECT_THROW(rig::rigs::make_rig(o), std::invalid_argument) << text;
    // In a scenario's faults: the rig refuses it before it simulates anything.
    rig::scenario::Scenario sc = short_move();
    sc.faults = {spec(text)};
    rig::sim::SimRig rig;
    try {
      rig.execute(sc, sc.seed);
      ADD_FAILURE() << text << " was accepted";
    } catch (const rig::RigAbort&) {
      ADD_FAILURE() << text << " started the run";
    } catch (const rig::RigError& e) {
      EXPECT_NE(std::string(e.what()).find("firmware-sim"), std::string::npos) << e.what();
    }
  }
  rig::rigs::RigOptions serial;
  serial.kind = "serial";
  serial.faults = {"drop,rate=1e-3"};
  EXPECT_THROW(rig::rigs::make_rig(serial), std::invalid_argument);
  rig_test::record_outcome(
      "bad input",
      "sim rig: faults it cannot model (stall, faults of the table link or clock, a slow disk)", 6,
      "refused before the run, naming firmware-sim", !HasFailure());
}

}  // namespace
