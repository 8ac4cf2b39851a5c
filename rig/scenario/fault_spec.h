#pragma once
// A fault to inject into the `firmware-sim` rig (docs/emulator.md, "Fault injection"): its text
// form is the one `rig run --fault`, a scenario's `faults:` list and `rig-firmware-sim --fault`
// share, `KIND,key=value,...`, e.g. `silence,device=table,dir=to-device,at=step+0.5,for=2`.
// Pure parsing here; the emulator (rig/emulator/fault_injector.h) applies them.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace rig::scenario {

enum class FaultKind {
  kCorrupt,    ///< a random bit of a byte flipped, at `rate` per byte
  kDrop,       ///< a byte lost, at `rate` per byte
  kDuplicate,  ///< a byte delivered twice, at `rate` per byte
  kSilence,    ///< no byte passes from `at` for `for` seconds
  kUnplug,     ///< the port (pty) closes at `at`; a new one opens `for` seconds later
  kReset,      ///< the device's AVR resets at `at` (its firmware starts again)
  kStall,      ///< the stepper of `axis` misses every pulse from `at` for `for` seconds
  kLimit,  ///< the `side` limit switch of `axis` closes beyond `position` (m or rad from the start)
  kImuStop,  ///< the MPU-9250 stops: `mode` nack (no I2C answer) or no-drdy (no data-ready)
  kClock,    ///< the device's crystal: `ppm` offset plus a random walk of `jitter_ppm` per sqrt(s)
  kDisk,  ///< the host's disk: every write of the raw capture takes `delay_ms` from `at` for `for`
          ///< (s from the capture's opening; applied by the host, not the emulator)
};
enum class FaultDevice { kTable, kImu, kBoth };
enum class FaultDirection { kToHost, kToDevice, kBoth };

struct FaultSpec {
  FaultKind kind = FaultKind::kCorrupt;
  FaultDevice device = FaultDevice::kBoth;
  FaultDirection direction = FaultDirection::kBoth;
  double rate = 0.0;              ///< per byte (corrupt, drop, duplicate)
  double at_s = 0.0;              ///< start, s of emulated time
  bool after_first_step = false;  ///< `at=step+T`: counted from the table's first STEP pulse
  double duration_s = std::numeric_limits<double>::infinity();  ///< `for`
  int axis = 0;
  bool max_side = true;   ///< limit: the max switch (else the min one)
  double position = 0.0;  ///< limit: closes at or beyond this position, m or rad from the start
  bool imu_nack = true;   ///< imu-stop: NACK every I2C transfer (else: no data-ready)
  double ppm = 0.0, jitter_ppm = 0.0;  ///< clock
  double delay_ms = 0.0;               ///< disk: how long each write takes
  std::uint64_t seed = 1;              ///< of the byte faults' random choices
  std::optional<int> repetition;       ///< scenario `faults:` only: applies to this repetition only

  /// The canonical text (what is passed on to the emulator).
  std::string text() const;
  bool applies_to(FaultDevice d) const { return device == FaultDevice::kBoth || device == d; }
  bool applies_to(FaultDirection d) const {
    return direction == FaultDirection::kBoth || direction == d;
  }
};

/// Parses one spec; on failure the message names the key and what is allowed.
std::variant<FaultSpec, std::string> parse_fault(std::string_view text);
const char* fault_kind_name(FaultKind k);

}  // namespace rig::scenario
