// Google Benchmark suites (BUILD_BENCHMARKS=ON): estimator throughput in samples per second per
// core, and the sim rig end to end. Run: build/bench/tests/bench/rig_bench
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <filesystem>

#include "hikz/eskf.h"
#include "hikz/pipelines.h"
#include "rig/runner/scenario_runner.h"
#include "rig/scenario/scenario_loader.h"
#include "rig/sim/sim_rig.h"

namespace {
// The allocator as `rig campaign` sets it (keep_freed_memory_for_the_next_run in
// rig/commands/campaign.cpp): without it every iteration pays the page faults of a fresh
// smoothing segment again, which `eskf` with its RTS pass then measures (3.7x slower, a third of
// it in the kernel) instead of the filter.
[[maybe_unused]] const bool kAllocatorAsInACampaign = [] {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  return true;
}();

const rig::scenario::Scenario& thesis(const char* name) {
  static std::map<std::string, rig::scenario::Scenario> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    auto r = rig::scenario::load_scenario_file(std::filesystem::path(RIG_SOURCE_DIR) /
                                               "scenarios/thesis" / name);
    if (!r) throw std::runtime_error(r.errors().front().to_string());
    it = cache.emplace(name, r.value()).first;
  }
  return it->second;
}

const rig::RunRecording& recording() {
  static const rig::RunRecording rec = [] {
    rig::sim::SimRig rig;
    return rig.execute(thesis("exp7_move_turn.yaml"), 1);
  }();
  return rec;
}

void run_pipeline(benchmark::State& state, std::unique_ptr<hikz::Estimator> (*make)()) {
  const auto& rec = recording();
  const auto ctx =
      rig::env::make_environment(thesis("exp7_move_turn.yaml").site).navigation_context();
  for (auto _ : state) {
    auto est = make();
    auto track = hikz::run_offline(*est, ctx, rec.data.imu, rec.data.mag, rec.data.rest);
    benchmark::DoNotOptimize(track.data());
  }
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(rec.data.imu.size()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

#define PIPELINE_BENCH(NAME, EXPR)                                              \
  void BM_##NAME(benchmark::State& s) {                                         \
    run_pipeline(s, []() -> std::unique_ptr<hikz::Estimator> { return EXPR; }); \
  }                                                                             \
  BENCHMARK(BM_##NAME)->Unit(benchmark::kMillisecond)

PIPELINE_BENCH(strapdown, hikz::make_estimator("strapdown"));
PIPELINE_BENCH(ikz, hikz::make_estimator("ikz"));
PIPELINE_BENCH(ikz_cf, hikz::make_estimator("ikz_cf"));
PIPELINE_BENCH(hikz, hikz::make_estimator("hikz"));
PIPELINE_BENCH(eskf, hikz::make_estimator("eskf"));
PIPELINE_BENCH(eskf_no_smoothing, [] {
  hikz::EskfSettings settings;
  settings.smoothing = false;
  return std::make_unique<hikz::EskfEstimator>(settings);
}());

void BM_sim_rig_record(benchmark::State& state, const char* scenario) {
  const auto& sc = thesis(scenario);
  rig::sim::SimRig rig;
  double simulated = 0;
  for (auto _ : state) {
    auto rec = rig.execute(sc, 1);
    simulated += rec.data.imu.back().t_s;
    benchmark::DoNotOptimize(rec.data.imu.data());
  }
  state.counters["simulated_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_sim_rig_record, exp7_move_turn, "exp7_move_turn.yaml")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_sim_rig_record, shaker_8_92hz, "shaker_8_92hz.yaml")
    ->Unit(benchmark::kMillisecond);

void BM_run_scenario(benchmark::State& state, const char* scenario) {
  const auto& sc = thesis(scenario);
  rig::sim::SimRig rig;
  rig::runner::RunOptions opt;
  opt.write_files = false;
  double simulated = 0;
  for (auto _ : state) {
    auto r = rig::runner::run_scenario(sc, rig, 0, opt);
    simulated += r.record.steps.value().back().end_s;
    benchmark::DoNotOptimize(r.outcome.data());
  }
  state.counters["simulated_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_run_scenario, exp7_move_turn, "exp7_move_turn.yaml")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_run_scenario, shaker_8_92hz, "shaker_8_92hz.yaml")
    ->Unit(benchmark::kMillisecond);
}  // namespace
