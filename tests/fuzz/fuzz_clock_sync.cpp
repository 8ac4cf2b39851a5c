// The host's clock mapping (protocols/clock_sync.h) fed fuzzed CLOCK replies: host send and
// receive times (finite, as a steady clock gives them; receive after send, any round trip up to
// 1 s) and any 32-bit device stamps, including wraps and jumps. Properties: the unwrapped stamp
// is congruent to the stamp modulo 2^32 and within half a wrap of the previous one; the fit and
// the host times it gives stay finite; a reply received before it was sent is refused.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "protocols/clock_sync.h"
#include "tests/fuzz/fuzz_check.h"

RIG_FUZZ_TARGET(clock_sync) {
  FuzzedDataProvider in(data, size);
  protocols::ClockSyncSettings s;
  s.window = in.ConsumeIntegralInRange<std::size_t>(1, 64);
  s.best = in.ConsumeIntegralInRange<std::size_t>(0, 64);
  protocols::ClockSync sync(s);
  protocols::TickUnwrapper unwrap;
  double host_s = in.ConsumeFloatingPointInRange<double>(0.0, 1e6);
  std::int64_t last = 0;
  bool started = false;
  while (in.remaining_bytes() > 0) {
    const std::uint32_t ticks = in.ConsumeIntegral<std::uint32_t>();
    host_s += in.ConsumeFloatingPointInRange<double>(0.0, 10.0);
    const double rtt_s = in.ConsumeFloatingPointInRange<double>(-0.1, 1.0);
    if (rtt_s < 0.0) {
      bool refused = false;
      try {
        sync.add(host_s, host_s + rtt_s, ticks);
      } catch (const std::invalid_argument&) {
        refused = true;
      }
      RIG_FUZZ_CHECK(refused);
      continue;
    }
    sync.add(host_s, host_s + rtt_s, ticks);
    RIG_FUZZ_CHECK(sync.size() <= s.window);
    const std::int64_t u = unwrap.unwrap(ticks);
    RIG_FUZZ_CHECK(static_cast<std::uint32_t>(u & 0xFFFFFFFF) == ticks);
    if (started) RIG_FUZZ_CHECK(std::llabs(u - last) <= (std::int64_t{1} << 31));
    last = u;
    started = true;
    const auto fit = sync.fit();
    RIG_FUZZ_CHECK(fit.has_value());
    RIG_FUZZ_CHECK(std::isfinite(fit->offset_s) && std::isfinite(fit->drift) &&
                   std::isfinite(fit->residual_s));
    RIG_FUZZ_CHECK(fit->pairs >= 1 && fit->pairs <= sync.size());
    RIG_FUZZ_CHECK(fit->min_rtt_s >= 0.0);
    RIG_FUZZ_CHECK(std::isfinite(sync.to_host_s(ticks)));
    RIG_FUZZ_CHECK(std::isfinite(static_cast<double>(sync.unwrap_stream(ticks))));
  }
  return 0;
}
