#include "rig/emulator/firmware_sim.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "protocols/rig_protocol.h"

namespace rig::emulator {
namespace {
constexpr int kLimitPins[4] = {RIG_PIN_LIMIT_MIN0, RIG_PIN_LIMIT_MAX0, RIG_PIN_LIMIT_MIN1,
                               RIG_PIN_LIMIT_MAX1};

/// The bus between the IMU streamer and the chip, where an injected fault can silence the chip.
class I2cGate final : public I2cSlave {
 public:
  I2cGate(I2cSlave& chip, const ImuChipState& state) : chip_(chip), state_(state) {}
  bool start(std::uint8_t address, bool read) override {
    open_ = state_ != ImuChipState::kNack;
    return open_ && chip_.start(address, read);
  }
  bool write(std::uint8_t byte) override { return open_ && chip_.write(byte); }
  std::uint8_t read() override { return open_ ? chip_.read() : 0xFF; }
  void stop() override {
    if (open_) chip_.stop();
  }

 private:
  I2cSlave& chip_;
  const ImuChipState& state_;
  bool open_ = true;
};
}  // namespace

std::uint64_t FirmwareSim::cycles_at(double t_s, double ppm) {
  return static_cast<std::uint64_t>(std::llround(t_s * kUnoClockHz * (1.0 + ppm * 1e-6)));
}
double FirmwareSim::time_at(std::uint64_t cycle, double ppm) {
  return static_cast<double>(cycle) / (kUnoClockHz * (1.0 + ppm * 1e-6));
}

std::uint64_t DeviceClock::cycles_at(double t_s) {
  return static_cast<std::uint64_t>(std::llround(clock_.device_time_at(t_s) * kUnoClockHz));
}

double DeviceClock::time_at(std::uint64_t cycle) const {
  return clock_.physical_time_at(static_cast<double>(cycle) / kUnoClockHz);
}

FirmwareSim::FirmwareSim(const scenario::Scenario& sc, const FirmwareSimOptions& o)
    : o_(o),
      table_clock_(o.table_clock_ppm, o.table_jitter_ppm, o.jitter_seed),
      imu_clock_(o.imu_clock_ppm, o.imu_jitter_ppm, o.jitter_seed + 1),
      physics_(sc, o.geometry) {
  const double inf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 2; ++a) {
    double lo = -inf, hi = inf;
    switch (physics_.role(a)) {
      case AxisRole::kLinearX:
        lo = sc.tables.linear.x.min_m, hi = sc.tables.linear.x.max_m;
        break;
      case AxisRole::kLinearY:
        lo = sc.tables.linear.y.min_m, hi = sc.tables.linear.y.max_m;
        break;
      case AxisRole::kRotaryYaw:
        lo = sc.tables.rotary.min_angle_rad, hi = sc.tables.rotary.max_angle_rad;
        break;
      case AxisRole::kShaker:
        lo = -sc.tables.shaker.stroke_limit_m / 2.0, hi = sc.tables.shaker.stroke_limit_m / 2.0;
        break;
      case AxisRole::kNone:
        break;
    }
    travel_[static_cast<std::size_t>(2 * a)] = lo;
    travel_[static_cast<std::size_t>(2 * a + 1)] = hi;
  }
  if (!o_.table_elf.empty()) {
    table_ = std::make_unique<AvrDevice>(o_.table_elf, "table controller");
    wire_table();
  }
  scenario::ImuSettings imu = sc.imu;
  imu.errors.seed = o_.seed;
  mpu_ = std::make_unique<VirtualMpu9250>(imu, env::make_environment(sc.site), [this] {
    return imu_ ? imu_clock_.time_at(imu_->cycle()) : time_s();
  });
  if (!o_.imu_elf.empty()) {
    imu_ = std::make_unique<AvrDevice>(o_.imu_elf, "IMU streamer");
    wire_imu();
  }
  if (!o_.truth_out.empty()) {
    truth_.open(o_.truth_out);
    if (!truth_) throw EmulatorError("cannot write the truth file " + o_.truth_out.string());
    truth_ << "t_us,p_n_x_m,p_n_y_m,p_n_z_m,v_n_x_mps,v_n_y_mps,v_n_z_mps,a_n_x_mps2,a_n_y_mps2,"
              "a_n_z_mps2,q_nb_w,q_nb_x,q_nb_y,q_nb_z,omega_nb_b_x_radps,omega_nb_b_y_radps,"
              "omega_nb_b_z_radps,axis0_steps,axis1_steps,platform_x_m\n";
    truth_.precision(9);
  }
}

FirmwareSim::~FirmwareSim() = default;

void FirmwareSim::wire_table() {
  // The switches start open (pull-ups read high) unless the axis powers up beyond an end.
  follow_end_switches();
  for (std::size_t k = 0; k < 4; ++k) {
    const PortPin p = uno_pin(kLimitPins[k]);
    table_->set_input(p.port, p.bit, !driven_closed_[k]);
  }
  const int dir_pins[2] = {RIG_PIN_DIR0, RIG_PIN_DIR1};
  const int step_pins[2] = {RIG_PIN_STEP0, RIG_PIN_STEP1};
  for (int a = 0; a < 2; ++a) {
    const PortPin dp = uno_pin(dir_pins[a]);
    table_->on_pin(dp.port, dp.bit, [this, a](std::uint64_t, bool level) {
      dir_level_[static_cast<std::size_t>(a)] = level;
    });
    const PortPin sp = uno_pin(step_pins[a]);
    table_->on_pin(sp.port, sp.bit, [this, a](std::uint64_t cycle, bool level) {
      // simavr may report a level twice (a port write and a compare output): edges only.
      const bool was = step_level_[static_cast<std::size_t>(a)];
      step_level_[static_cast<std::size_t>(a)] = level;
      if (!level || was) return;  // the driver steps on the rising edge (A4988/DRV8825)
      const int dir = dir_level_[static_cast<std::size_t>(a)] ? 1 : -1;  // DIR high: + direction
      if (o_.record_steps) edges_.push_back({a, cycle, dir});
      if (drivers_disabled_) return;  // a disabled driver ignores STEP
      const double t = table_clock_.time_at(cycle);
      if (!first_step_s_) first_step_s_ = t;
      if (step_filter_ && !step_filter_(a, t)) return;  // a stalled motor misses the pulse
      physics_.step(a, dir, t);
    });
  }
  const PortPin en = uno_pin(RIG_PIN_ENABLE);
  table_->on_pin(en.port, en.bit, [this](std::uint64_t, bool level) { drivers_disabled_ = level; });
}

void FirmwareSim::set_limit_switch(int axis, bool max_side, bool closed) {
  const std::size_t k = static_cast<std::size_t>(2 * axis + (max_side ? 1 : 0));
  fault_closed_.at(k) = closed;
  drive_switch(k);
}

bool FirmwareSim::switch_closed(int axis, bool max_side) const {
  return driven_closed_.at(static_cast<std::size_t>(2 * axis + (max_side ? 1 : 0)));
}

void FirmwareSim::drive_switch(std::size_t k) {
  const bool closed = fault_closed_[k] || travel_closed_[k];
  if (closed == driven_closed_[k]) return;
  driven_closed_[k] = closed;
  if (!table_) return;
  const PortPin p = uno_pin(kLimitPins[k]);
  table_->set_input(p.port, p.bit, !closed);  // a closed switch pulls the pin low
}

void FirmwareSim::follow_end_switches() {
  // The actuator of a switch is the axis's step position (linear, rotary) or the shaker
  // motor's platform: strictly beyond the end, so that a move to the limit itself leaves the
  // switch open and the HOME back-off opens it exactly at the limit's step.
  for (int a = 0; a < 2; ++a) {
    if (physics_.role(a) == AxisRole::kNone) continue;
    const double x = physics_.position(a);
    const auto k = static_cast<std::size_t>(2 * a);
    travel_closed_[k] = x < travel_[k] - physics_.step_size(a) / 2.0;
    travel_closed_[k + 1] = x > travel_[k + 1] + physics_.step_size(a) / 2.0;
    drive_switch(k);
    drive_switch(k + 1);
  }
}

void FirmwareSim::reset_device(AvrDevice& device) {
  device.reset();  // the switches and INT keep their levels (AvrDevice::set_input)
  if (&device == imu_.get()) {
    imu_line_.clear();
    imu_sequencer_ = protocols::DeviceSequencer{};
  }
}

void FirmwareSim::wire_imu() {
  i2c_gate_ = std::make_unique<I2cGate>(*mpu_, chip_state_);
  imu_->attach_i2c(i2c_gate_.get());
  const PortPin ip = uno_pin(RIG_PIN_IMU_INT);
  mpu_->on_int([this, ip](bool level) { imu_->set_input(ip.port, ip.bit, level); });
  imu_->set_input(ip.port, ip.bit, false);  // INT idles low (active high after reset)
  imu_->on_uart_receive([this](std::uint8_t b) { watch_imu_command(b); });
}

void FirmwareSim::watch_imu_command(std::uint8_t byte) {
  if (byte >= 0x80) return;  // real-time bytes never enter a line (protocol section 3)
  if (byte != '\n') {
    if (imu_line_.size() <= RIG_MAX_LINE) imu_line_.push_back(static_cast<char>(byte));
    return;
  }
  const protocols::ParsedLine line = protocols::parse_line(imu_line_);
  imu_line_.clear();
  if (line.status != protocols::LineStatus::kOk) return;
  if (imu_sequencer_.on_line(line).disposition != protocols::LineDisposition::kExecute) return;
  if (line.verb == "STREAM" && line.args.size() == 1 && line.args[0] == 1) mpu_->restart_noise();
}

double FirmwareSim::time_s() const {
  return static_cast<double>(quantum_ * o_.quantum_cycles) / kUnoClockHz;
}

bool FirmwareSim::run_until(double t_s) {
  while (time_s() < t_s - 1e-12)
    if (!run_quantum()) return false;
  return true;
}

bool FirmwareSim::run_quantum() {
  const double t1 = static_cast<double>((quantum_ + 1) * o_.quantum_cycles) / kUnoClockHz;
  bool ok = true;
  // 1. The table controller: its pulses are stamped as they happen.
  if (table_) ok = table_->run_until(table_clock_.cycles_at(t1)) && ok;
  // 2. The tables move with those pulses, to t1.
  physics_.advance_to(t1);
  follow_end_switches();
  write_truth();
  // 3. The chip samples that motion; what it makes visible is delivered at the exact cycle.
  const auto events = mpu_->advance_to(
      t1, [this](double t, double window) { return physics_.imu_mean(t, window); });
  if (imu_) {
    for (const ChipEvent& e : events) {
      if (chip_state_ == ImuChipState::kNoDataReady) continue;  // no sample, no INT
      const std::uint64_t c = imu_clock_.cycles_at(e.t_s);
      imu_->schedule(c, [this, e] { mpu_->deliver(e); });
      if (e.kind == ChipEvent::Kind::kDataReady)
        imu_->schedule(c + cycles_at(VirtualMpu9250::kIntPulseS, imu_clock_.ppm_now()),
                       [this] { mpu_->end_int_pulse(); });
    }
    ok = imu_->run_until(imu_clock_.cycles_at(t1)) && ok;
  } else {
    for (const ChipEvent& e : events) mpu_->deliver(e);
  }
  ++quantum_;
  if (after_quantum_) after_quantum_();
  if (o_.pace) {
    const auto now = std::chrono::steady_clock::now();
    if (!wall_start_) wall_start_ = now;
    double wall = std::chrono::duration<double>(now - *wall_start_).count();
    // Catch up on short lags (the scheduler took the core for a few time slices), but never on
    // long ones: when the emulator has fallen more than kMaxLag behind the wall clock (a loaded
    // machine, the start-up), the wall clock's origin moves so that emulated time goes on at
    // most at real speed. A long burst would squeeze the host's 200 ms heartbeats into more
    // than the firmware's 1 s dead-man timeout of emulated time; with 100 ms of catch-up two
    // heartbeats are at most 300 ms of emulated time apart. (A 5 ms bound made every lost time
    // slice permanent: the emulated clock ran 1-3 % slow beside other work.)
    constexpr double kMaxLag = 100e-3;
    if (wall - t1 > kMaxLag) {
      const double slip = wall - t1 - kMaxLag;
      *wall_start_ += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(slip));
      slipped_s_ += slip;
      wall -= slip;
    }
    lag_s_ = std::max(0.0, wall - t1);
    // Sleep when more than 1 ms ahead: the host's timeouts then see hardware timing.
    if (t1 - wall > 1e-3) std::this_thread::sleep_for(std::chrono::duration<double>(t1 - wall));
  }
  return ok;
}

void FirmwareSim::write_truth() {
  if (!truth_.is_open()) return;
  // Rows at whole steps of the table device's microsecond clock (cycles / 16).
  const double dt_us = 1e6 / o_.truth_rate_hz;
  for (;;) {
    const double t_us = static_cast<double>(next_truth_row_) * dt_us;
    const double t = table_clock_.time_at(static_cast<std::uint64_t>(std::llround(t_us * 16.0)));
    if (t > physics_.time_s() + 1e-12) break;
    const hikz::MotionState m = physics_.imu_at(t);
    truth_ << t_us << ',' << m.p_n.x() << ',' << m.p_n.y() << ',' << m.p_n.z() << ',' << m.v_n.x()
           << ',' << m.v_n.y() << ',' << m.v_n.z() << ',' << m.a_n.x() << ',' << m.a_n.y() << ','
           << m.a_n.z() << ',' << m.q_nb.w() << ',' << m.q_nb.x() << ',' << m.q_nb.y() << ','
           << m.q_nb.z() << ',' << m.omega_nb_b.x() << ',' << m.omega_nb_b.y() << ','
           << m.omega_nb_b.z() << ',' << physics_.steps(0) << ',' << physics_.steps(1) << ','
           << physics_.platform_m() << '\n';
    // flushed every 100 rows: a reader (a test, a crash) sees the motion to within 0.1 s
    if (++next_truth_row_ % 100 == 0) truth_.flush();
  }
}

}  // namespace rig::emulator
