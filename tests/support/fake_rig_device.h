#pragma once
// A test-only rig device on a pty pair: the table controller or the IMU streamer as the
// protocol specifies them (protocols/README.md), built on the protocols codec, with fault
// injection (a dropped ACK, a corrupted frame, silence, another protocol version, a clock
// offset and drift). Runs in its own thread; the host opens slave_path() like a real port.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "protocols/command_line.h"
#include "protocols/frame.h"
#include "protocols/messages.h"
#include "protocols/mpu9250_registers.h"

namespace rig_test {

struct FakeDeviceOptions {
  std::uint8_t kind = RIG_DEVICE_TABLE;
  std::uint16_t protocol_version = RIG_PROTOCOL_VERSION;
  std::string name = "fake";
  std::uint8_t rx_buffer_bytes = 128;
  double clock_offset_s = 0.0;     ///< device time at the host's steady_clock epoch of start()
  double clock_drift = 0.0;        ///< device runs (1 + drift) times as fast
  std::set<int> drop_ack_of_line;  ///< the first ACK of these line seqs is not sent
  std::set<int> corrupt_frame;  ///< these frame numbers (0-based, after HELLO) get one bit flipped
  int silent_after_lines = -1;  ///< stop answering after this many lines (-1: never)
  bool answer_hello = true;
  double imu_rate_hz = 500.0;
  /// Corrupt the first frame sent after the ACK of a scheduled MOVE (a frame lost on the line
  /// while the motion waits for its start).
  bool corrupt_frame_after_scheduled_move = false;
};

class FakeDevice {
 public:
  explicit FakeDevice(FakeDeviceOptions o = {}) : o_(std::move(o)) {
    int slave = -1;
    char name[128] = {};
    if (openpty(&master_, &slave, name, nullptr, nullptr) != 0)
      throw std::runtime_error("openpty failed");
    termios t{};
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    slave_keep_ = slave;  // held open so that the master never sees a hang-up between opens
    slave_path_ = name;
    epoch_ = std::chrono::steady_clock::now();
    thread_ = std::thread([this] { loop(); });
  }
  ~FakeDevice() {
    stop_ = true;
    thread_.join();
    close(master_);
    close(slave_keep_);
  }
  const std::string& slave_path() const { return slave_path_; }

  // ---- what the device saw (thread-safe reads)
  int executed(const std::string& verb) const {
    std::lock_guard lock(m_);
    const auto it = executed_.find(verb);
    return it == executed_.end() ? 0 : it->second;
  }
  int realtime_count(std::uint8_t b) const {
    std::lock_guard lock(m_);
    const auto it = realtime_.find(b);
    return it == realtime_.end() ? 0 : it->second;
  }
  int lines_received() const { return lines_.load(); }
  /// The device clock at a host steady_clock time point.
  double device_s(std::chrono::steady_clock::time_point t) const {
    return o_.clock_offset_s +
           std::chrono::duration<double>(t - epoch_).count() * (1.0 + o_.clock_drift);
  }

 private:
  using Clock = std::chrono::steady_clock;
  struct Axis {
    std::int32_t pos = 0, min = -1000000, max = 1000000, max_rate = 1000000, max_accel = 10000000;
    bool configured = false;
    // a motion in progress
    std::optional<std::uint8_t> cmd;
    Clock::time_point done_at;
    std::int32_t target = 0;
    std::uint32_t steps = 0;
    // a MOVE scheduled at a device time (protocols/README.md section 6): the controller stays
    // IDLE until then, as the real one does
    std::optional<std::uint8_t> pending_cmd;
    std::uint32_t pending_start_us = 0, pending_steps = 0;
    std::int32_t pending_target = 0;
    double pending_duration_s = 0.0;
    // playback
    std::int32_t play_n = 0, play_dt_us = 0, play_have = 0;
    std::vector<std::int16_t> play;
    bool play_started = false;
    Clock::time_point play_t0;
  };

  std::uint32_t now_us() const {
    const double s = device_s(Clock::now());
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(s * 1e6)) &
                                      0xFFFFFFFFull);
  }

  void send(const protocols::Frame& f0) {
    protocols::Frame f = f0;
    f.seq = frame_seq_++;
    auto bytes = protocols::encode_frame(f);
    if ((o_.corrupt_frame.count(static_cast<int>(f.seq)) && hello_done_) || corrupt_next_) {
      bytes[bytes.size() / 2] ^= 0x10;
      corrupt_next_ = false;
    }
    std::size_t off = 0;
    while (off < bytes.size()) {
      const ssize_t n = write(master_, bytes.data() + off, bytes.size() - off);
      if (n <= 0) return;
      off += static_cast<std::size_t>(n);
    }
  }
  template <typename P>
  void send_payload(const P& p) {
    send(protocols::make_frame(p, 0));
  }
  void ack(std::uint8_t seq, std::uint8_t code, std::uint16_t info = 0) {
    seqr_.remember_ack(code, info);
    if (o_.drop_ack_of_line.count(seq) && !dropped_.count(seq)) {
      dropped_.insert(seq);
      return;
    }
    send_payload(protocols::AckPayload{seq, code, seqr_.expected(), 0, info});
  }
  void event(std::uint8_t ev, int axis, std::uint8_t cmd, const Axis& a) {
    send_payload(protocols::EventPayload{now_us(), ev, static_cast<std::uint8_t>(axis), cmd, 0,
                                         a.pos, a.steps});
  }

  /// The real-time STATUS: MOVING while an axis executes a motion, IDLE otherwise (a scheduled
  /// motion that has not started included, as on the controller).
  void send_status() {
    protocols::StatusPayload st;
    st.t_us = now_us();
    st.state = RIG_STATE_IDLE;
    for (int i = 0; i < 2; ++i) {
      st.axes[static_cast<std::size_t>(i)].position_steps = axes_[i].pos;
      if (axes_[i].cmd) st.state = RIG_STATE_MOVING;
    }
    send_payload(st);
  }

  void on_line(const std::string& text) {
    ++lines_;
    if (o_.silent_after_lines >= 0 && lines_ > o_.silent_after_lines) return;
    const auto p = protocols::parse_line(text);
    const auto d = seqr_.on_line(p);
    if (d.disposition == protocols::LineDisposition::kReject) {
      send_payload(protocols::AckPayload{p.seq.value_or(0), d.code, d.next_expected_seq, 0, 0});
      return;
    }
    if (d.disposition == protocols::LineDisposition::kRepeatAck) {
      send_payload(
          protocols::AckPayload{*p.seq, seqr_.last_code(), seqr_.expected(), 0, seqr_.last_info()});
      return;
    }
    {
      std::lock_guard lock(m_);
      ++executed_[p.verb];
    }
    execute(p);
  }

  void execute(const protocols::ParsedLine& p) {
    const std::uint8_t seq = *p.seq;
    const auto& a = p.args;
    auto axis_ok = [&](std::size_t i) { return a.size() > i && (a[i] == 0 || a[i] == 1); };
    if (p.verb == "HELLO") {
      if (!o_.answer_hello) return;
      frame_seq_ = 0;
      hello_done_ = false;
      const int host_major = a.empty() ? 0 : a[0] >> 8, host_minor = a.empty() ? 0 : a[0] & 0xFF;
      const int dev_major = o_.protocol_version >> 8, dev_minor = o_.protocol_version & 0xFF;
      // the older side refuses: the device when it is older, else the host after HELLO
      if (dev_major < host_major || (dev_major == host_major && dev_minor < host_minor)) {
        ack(seq, RIG_CODE_VERSION, o_.protocol_version);
        return;
      }
      ack(seq, RIG_CODE_OK);
      send_payload(protocols::HelloPayload{o_.protocol_version, o_.kind, 1, 2, 3, 0x1D0F, 1000000,
                                           o_.rx_buffer_bytes, o_.name});
      hello_done_ = true;
    } else if (p.verb == "CLOCK") {
      ack(seq, RIG_CODE_OK);
      send_payload(protocols::ClockPayload{now_us()});
    } else if (p.verb == "STATUS") {
      ack(seq, RIG_CODE_OK);
      protocols::StatusPayload st;
      st.t_us = now_us();
      for (int i = 0; i < 2; ++i)
        st.axes[static_cast<std::size_t>(i)].position_steps = axes_[i].pos;
      send_payload(st);
    } else if (p.verb == "CONFIG" && axis_ok(0) && a.size() == 6) {
      Axis& x = axes_[a[0]];
      x.min = a[1], x.max = a[2], x.max_rate = a[3], x.max_accel = a[4], x.configured = true;
      ack(seq, RIG_CODE_OK, 0xC0DE);
    } else if (p.verb == "ENABLE" || p.verb == "DEADMAN" || p.verb == "UNLOCK") {
      ack(seq, RIG_CODE_OK);
    } else if (p.verb == "MOVE" && axis_ok(0) && (a.size() == 4 || a.size() == 5)) {
      Axis& x = axes_[a[0]];
      if (!x.configured) return ack(seq, RIG_CODE_NOT_CONFIGURED);
      if (x.cmd || x.pending_cmd) return ack(seq, RIG_CODE_BUSY);
      if (a[1] < x.min || a[1] > x.max) return ack(seq, RIG_CODE_SOFT_LIMIT);
      if (a[2] <= 0 || a[3] <= 0 || a[2] > x.max_rate || a[3] > x.max_accel)
        return ack(seq, RIG_CODE_RATE_LIMIT);
      ack(seq, RIG_CODE_OK);
      // trapezoid duration of |d| steps at rate v, accel acc
      const double d = std::abs(a[1] - x.pos), v = a[2], acc = a[3];
      const double t = d * acc >= v * v ? d / v + v / acc : 2.0 * std::sqrt(d / acc);
      if (a.size() == 5) {
        x.pending_cmd = seq;
        x.pending_start_us = static_cast<std::uint32_t>(a[4]);
        x.pending_target = a[1];
        x.pending_steps = static_cast<std::uint32_t>(d);
        x.pending_duration_s = t;
        corrupt_next_ = o_.corrupt_frame_after_scheduled_move;
        return;
      }
      start_motion(a[0], seq, a[1], static_cast<std::uint32_t>(d), t);
    } else if (p.verb == "SINE" && axis_ok(0) && a.size() == 5) {
      Axis& x = axes_[a[0]];
      if (x.cmd) return ack(seq, RIG_CODE_BUSY);
      ack(seq, RIG_CODE_OK);
      const double f = a[1] * 1e-3;
      start_motion(a[0], seq, x.pos, static_cast<std::uint32_t>(4.0 * a[2] * a[3]), a[3] / f);
    } else if (p.verb == "HOME" && axis_ok(0)) {
      ack(seq, RIG_CODE_OK);
      start_motion(a[0], seq, axes_[a[0]].min, 0, 0.01);
    } else if (p.verb == "STOP" && axis_ok(0)) {
      ack(seq, RIG_CODE_OK);
      Axis& x = axes_[a[0]];
      if (x.cmd) {
        event(RIG_EVENT_ABORTED, a[0], *x.cmd, x);
        x.cmd.reset();
      }
    } else if (p.verb == "PLAY" && axis_ok(0) && a.size() == 3) {
      Axis& x = axes_[a[0]];
      ack(seq, RIG_CODE_OK);
      x.play_n = a[2], x.play_dt_us = a[1], x.play_have = 0,
      x.play.assign(static_cast<std::size_t>(a[2]), 0);
      x.play_started = false;
      x.cmd = seq;
      x.done_at = Clock::time_point::max();
      play_axis_ = a[0];
    } else if (p.verb == "PDATA" && play_axis_ >= 0 && a.size() == 1) {
      Axis& x = axes_[play_axis_];
      const int free = kPlayCapacity - (x.play_have - consumed(x));
      if (static_cast<int>(p.pdata.size()) > free)
        return ack(seq, RIG_CODE_BUFFER_FULL, static_cast<std::uint16_t>(free));
      for (std::size_t i = 0; i < p.pdata.size() && a[0] + static_cast<int>(i) < x.play_n; ++i)
        x.play[static_cast<std::size_t>(a[0]) + i] = p.pdata[i];
      x.play_have = std::max(x.play_have, a[0] + static_cast<int>(p.pdata.size()));
      ack(seq, RIG_CODE_OK, static_cast<std::uint16_t>(free - static_cast<int>(p.pdata.size())));
      if (!x.play_started && (x.play_have >= x.play_n || x.play_have >= kPlayCapacity * 3 / 4)) {
        x.play_started = true;
        x.play_t0 = Clock::now();
        x.steps = 0;
        event(RIG_EVENT_MOTION_START, play_axis_, *x.cmd, x);
        x.done_at = x.play_t0 + std::chrono::microseconds(static_cast<std::int64_t>(x.play_dt_us) *
                                                          (x.play_n - 1));
        x.target = x.pos + x.play.back();
      }
    } else if (p.verb == "IMUCFG" && a.size() == 4) {
      ack(seq, RIG_CODE_OK);
      imu_cfg_.accel_fs = static_cast<std::uint8_t>(a[0]),
      imu_cfg_.gyro_fs = static_cast<std::uint8_t>(a[1]);
      imu_cfg_.dlpf_cfg = static_cast<std::uint8_t>(a[2]),
      imu_cfg_.smplrt_div = static_cast<std::uint8_t>(a[3]);
      send_payload(imu_cfg_);
    } else if (p.verb == "MAGCFG" && a.size() == 2) {
      ack(seq, RIG_CODE_OK);
      imu_cfg_.ak_mode = static_cast<std::uint8_t>(a[0]),
      imu_cfg_.ak_bits = static_cast<std::uint8_t>(a[1]);
      imu_cfg_.asa = {176, 177, 165};
      send_payload(imu_cfg_);
    } else if (p.verb == "STREAM" && a.size() == 1) {
      ack(seq, RIG_CODE_OK);
      streaming_ = a[0] != 0;
      next_sample_ = Clock::now();
    } else {
      ack(seq, RIG_CODE_SYNTAX);
    }
  }

  static constexpr int kPlayCapacity = 64;
  int consumed(const Axis& x) const {
    if (!x.play_started) return 0;
    const auto us =
        std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - x.play_t0).count();
    return std::min(x.play_n, static_cast<int>(us / std::max(1, x.play_dt_us)));
  }

  void start_motion(int axis, std::uint8_t seq, std::int32_t target, std::uint32_t steps,
                    double duration_s) {
    Axis& x = axes_[axis];
    x.cmd = seq;
    x.target = target;
    x.steps = 0;
    event(RIG_EVENT_MOTION_START, axis, seq, x);
    x.steps = steps;
    x.done_at =
        Clock::now() + std::chrono::microseconds(static_cast<std::int64_t>(duration_s * 1e6));
  }

  void tick() {
    const auto now = Clock::now();
    for (int i = 0; i < 2; ++i) {
      Axis& x = axes_[i];
      if (x.pending_cmd && static_cast<std::int32_t>(now_us() - x.pending_start_us) >= 0) {
        const std::uint8_t seq = *x.pending_cmd;
        x.pending_cmd.reset();
        start_motion(i, seq, x.pending_target, x.pending_steps, x.pending_duration_s);
      }
      if (x.cmd && now >= x.done_at) {
        if (x.play_started) x.steps = static_cast<std::uint32_t>(std::abs(x.play.back()));
        x.pos = x.target;
        event(RIG_EVENT_MOTION_DONE, i, *x.cmd, x);
        x.cmd.reset();
        x.play_started = false;
        if (play_axis_ == i) play_axis_ = -1;
      }
    }
    if (streaming_ && now >= next_sample_) {
      namespace mpu = protocols::mpu9250;
      while (next_sample_ <= now) {
        mpu::AccelGyroReading r;
        r.specific_force_mps2 = {0.0, 0.0, mpu::kStandardGravity};  // flat, Z up, at rest
        r.temperature_C = 25.0;
        protocols::ImuSamplePayload s;
        s.t_us =
            static_cast<std::uint32_t>(std::llround(device_s(next_sample_) * 1e6) & 0xFFFFFFFFll);
        s.sample_index = sample_index_++;
        s.regs = mpu::encode(r, static_cast<mpu::AccelFullScale>(imu_cfg_.accel_fs),
                             static_cast<mpu::GyroFullScale>(imu_cfg_.gyro_fs));
        send_payload(s);
        if (sample_index_ % 5 == 0) {
          protocols::MagSamplePayload m;
          m.t_us = s.t_us;
          m.regs = mpu::encode({20e-6, 0.0, 45e-6}, imu_cfg_.asa);
          send_payload(m);
        }
        next_sample_ += std::chrono::microseconds(static_cast<std::int64_t>(1e6 / o_.imu_rate_hz));
      }
    }
  }

  void loop() {
    std::string line;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      const int r = poll(&p, 1, 1);
      if (r > 0 && (p.revents & POLLIN)) {
        std::uint8_t buf[512];
        const ssize_t n = read(master_, buf, sizeof buf);
        for (ssize_t i = 0; i < n; ++i) {
          const std::uint8_t b = buf[i];
          if (b >= 0x80) {
            {
              std::lock_guard lock(m_);
              ++realtime_[b];
              if (b == RIG_RT_ESTOP)
                for (auto& x : axes_) x.cmd.reset(), x.pending_cmd.reset();
            }
            if (b == RIG_RT_STATUS) send_status();
            continue;
          }
          line.push_back(static_cast<char>(b));
          if (b == '\n') {
            on_line(line);
            line.clear();
          }
        }
      }
      tick();
    }
  }

  FakeDeviceOptions o_;
  int master_ = -1, slave_keep_ = -1;
  std::string slave_path_;
  Clock::time_point epoch_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  mutable std::mutex m_;
  std::map<std::string, int> executed_;
  std::map<std::uint8_t, int> realtime_;
  std::atomic<int> lines_{0};
  protocols::DeviceSequencer seqr_;
  std::uint16_t frame_seq_ = 0;
  bool hello_done_ = false;
  bool corrupt_next_ = false;
  std::set<int> dropped_;
  Axis axes_[2];
  int play_axis_ = -1;
  protocols::ImuConfigPayload imu_cfg_{1, 1, 1, 1, 0, 16, {128, 128, 128}, 0x71, 0x48};
  bool streaming_ = false;
  Clock::time_point next_sample_;
  std::uint16_t sample_index_ = 0;
};

}  // namespace rig_test
