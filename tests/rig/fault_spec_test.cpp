// Fault specs (rig/scenario/fault_spec.h): the text of `rig run --fault`, of a scenario's
// `faults:` and of `rig-firmware-sim --fault`. Round trips, and bad specs refused with the key
// and what is allowed (at the item's line and column in a scenario).
#include "rig/scenario/fault_spec.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "rig/scenario/scenario_loader.h"
#include "support/reliability_log.h"

using rig::scenario::FaultKind;
using rig::scenario::parse_fault;

namespace {

rig::scenario::FaultSpec ok(const std::string& text) {
  auto f = parse_fault(text);
  if (auto* e = std::get_if<std::string>(&f)) ADD_FAILURE() << *e;
  return std::get<rig::scenario::FaultSpec>(f);
}

TEST(FaultSpec, ParsesEveryKindAndItsTextParsesBackToTheSame) {
  for (const char* t :
       {"corrupt,device=imu,dir=to-host,rate=1e-3,seed=3", "drop,rate=0.5",
        "duplicate,rate=1e-4,at=2,for=1", "silence,device=table,dir=to-device,at=step+0.5,for=2",
        "unplug,device=imu,at=step+0.3,for=1", "reset,device=table,at=step+0.5",
        "stall,axis=1,at=3,for=0.5", "limit,axis=0,side=min,position=-0.05",
        "imu-stop,mode=no-drdy,at=1", "clock,device=imu,ppm=300,jitter_ppm=20,seed=2",
        "unplug,device=imu,at=1,repetition=0", "disk,delay_ms=250,at=1.5,for=2"}) {
    const auto f = ok(t);
    const auto g = ok(f.text());
    EXPECT_EQ(g.text(), f.text()) << t;
    // The text carries every field (the emulator gets the spec as text): a field left out of
    // it would round-trip to its default on both sides and still compare equal above.
    EXPECT_EQ(g.kind, f.kind) << t;
    EXPECT_EQ(g.device, f.device) << t;
    EXPECT_EQ(g.direction, f.direction) << t;
    EXPECT_EQ(g.rate, f.rate) << t;
    EXPECT_EQ(g.at_s, f.at_s) << t;
    EXPECT_EQ(g.after_first_step, f.after_first_step) << t;
    EXPECT_EQ(g.duration_s, f.duration_s) << t;
    EXPECT_EQ(g.axis, f.axis) << t;
    EXPECT_EQ(g.max_side, f.max_side) << t;
    EXPECT_EQ(g.imu_nack, f.imu_nack) << t;
    EXPECT_EQ(g.ppm, f.ppm) << t;
    EXPECT_EQ(g.jitter_ppm, f.jitter_ppm) << t;
    EXPECT_EQ(g.delay_ms, f.delay_ms) << t;
    EXPECT_EQ(g.repetition, f.repetition) << t;
    const bool seeded = f.kind == FaultKind::kCorrupt || f.kind == FaultKind::kDrop ||
                        f.kind == FaultKind::kDuplicate || f.kind == FaultKind::kClock;
    if (seeded) {
      EXPECT_EQ(g.seed, f.seed) << t;
    }
    if (f.kind == FaultKind::kLimit) {
      EXPECT_EQ(g.position, f.position) << t;
    }
  }
  EXPECT_EQ(ok("clock,device=imu,ppm=300,jitter_ppm=20,seed=2").text(),
            "clock,device=imu,ppm=300,jitter_ppm=20,seed=2");
  const auto s = ok("silence,device=table,dir=to-device,at=step+0.5,for=2");
  EXPECT_EQ(s.kind, FaultKind::kSilence);
  EXPECT_TRUE(s.after_first_step);
  EXPECT_DOUBLE_EQ(s.at_s, 0.5);
  EXPECT_DOUBLE_EQ(s.duration_s, 2.0);
  EXPECT_EQ(ok("unplug,device=imu,at=1,repetition=0").repetition, 0);
}

TEST(FaultSpec, RefusesABadSpecNamingTheKeyAndWhatIsAllowed) {
  const std::pair<const char*, const char*> cases[] = {
      {"melt", "unknown kind 'melt'"},
      {"corrupt", "needs rate"},
      {"corrupt,rate=2", "rate=2 is not a number in [0, 1]"},
      {"drop,rate=nan", "rate=nan"},
      {"silence,dir=sideways", "allowed: to-host, to-device, both"},
      {"reset,at=1", "needs device=table or device=imu"},
      {"limit,axis=0", "needs position"},
      {"silence,colour=red", "unknown key 'colour'"},
      {"silence,at", "'at' is not key=value"},
      {"stall,axis=2", "axis=2"},
      {"disk", "disk needs delay_ms"},
      {"disk,delay_ms=100,at=step+1", "counts from the opening of the raw capture"},
  };
  long n = 0;
  for (const auto& [text, want] : cases) {
    auto f = parse_fault(text);
    ASSERT_TRUE(std::holds_alternative<std::string>(f)) << text;
    EXPECT_NE(std::get<std::string>(f).find(want), std::string::npos)
        << text << ": " << std::get<std::string>(f);
    ++n;
  }
  rig_test::record_outcome("bad input", "malformed fault specs (--fault, faults:)", n,
                           "each refused naming the key and the allowed values", !HasFailure());
}

TEST(FaultSpec, AScenarioWithABadFaultIsRefusedAtItsLineAndColumn) {
  std::ifstream in(std::string(RIG_SOURCE_DIR) +
                   "/scenarios/faults/imu_unplug_first_repetition.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  // the good file loads, with its fault for repetition 0
  auto good = rig::scenario::load_scenario_text(text, "x.yaml");
  ASSERT_TRUE(good) << good.errors().front().to_string();
  ASSERT_EQ(good.value().faults.size(), 1u);
  EXPECT_EQ(good.value().faults[0].kind, FaultKind::kUnplug);
  // a bad one is refused at its place
  const auto at = text.find("\"unplug");
  text.replace(at, 7, "\"unplig");
  auto bad = rig::scenario::load_scenario_text(text, "x.yaml");
  ASSERT_FALSE(bad);
  const std::string msg = bad.errors().front().to_string();
  EXPECT_NE(msg.find("x.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown kind 'unplig'"), std::string::npos) << msg;
}

}  // namespace
