// The rig-firmware-sim process: its pseudo-terminals, several instances at once, and bytes at
// 500000 baud through an echo firmware without loss.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/emulator_process.h"

namespace {

using rig_test::EmulatorProcess;
const std::string kEchoScenario =
    std::string(RIG_SOURCE_DIR) + "/scenarios/examples/linear_x_plus.yaml";

using Clock = std::chrono::steady_clock;

int open_port(const std::string& path) {
  const int fd = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return fd;
  termios t{};
  tcgetattr(fd, &t);
  cfmakeraw(&t);
  tcsetattr(fd, TCSANOW, &t);
  return fd;
}

/// Writes `data` and reads back as much within the timeout, interleaved (the pty holds only a
/// few kB in each direction).
std::vector<std::uint8_t> echo(int fd, const std::vector<std::uint8_t>& data,
                               std::chrono::seconds timeout) {
  std::vector<std::uint8_t> got;
  std::size_t sent = 0;
  const auto end = Clock::now() + timeout;
  while (got.size() < data.size() && Clock::now() < end) {
    if (sent < data.size()) {
      const ssize_t n =
          write(fd, data.data() + sent, std::min<std::size_t>(256, data.size() - sent));
      if (n > 0) sent += static_cast<std::size_t>(n);
    }
    std::uint8_t buf[4096];
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 2) > 0) {
      const ssize_t n = read(fd, buf, sizeof buf);
      if (n > 0) got.insert(got.end(), buf, buf + n);
    }
  }
  return got;
}

const std::string kEcho = EMULATOR_FIXTURE_DIR "/uart_echo.elf";

TEST(EmulatorProcess, PrintsItsTwoPortsAndEchoesTenKilobytesWithoutLoss) {
  // GIVEN the emulator running the echo fixture on both devices
  EmulatorProcess p(kEcho, kEcho, kEchoScenario);
  const auto ports = nlohmann::json::parse(p.first_line());
  const std::string table = ports.at("table_port"), imu = ports.at("imu_port");
  EXPECT_EQ(table.rfind("/dev/pts/", 0), 0u);
  EXPECT_NE(table, imu);
  // WHEN 10 kB of random bytes (every value) go to the table port
  std::mt19937 rng(3);
  std::vector<std::uint8_t> data(10240);
  for (auto& b : data) b = static_cast<std::uint8_t>(rng());
  const int fd = open_port(table);
  ASSERT_GE(fd, 0);
  const auto t0 = Clock::now();
  const auto got = echo(fd, data, std::chrono::seconds(10));
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  close(fd);
  // THEN every byte comes back, in order
  ASSERT_EQ(got.size(), data.size());
  EXPECT_TRUE(got == data);
  // AND no faster than the line allows: 10240 bytes x 10 bits at 500000 baud = 0.205 s of
  // emulated time, which the pacing keeps from running ahead of the wall clock
  EXPECT_GT(wall_s, 0.2);
  // AND SIGTERM ends it cleanly
  p.terminate();
  EXPECT_EQ(p.wait_exit(std::chrono::seconds(3)), 0);
}

TEST(EmulatorProcess, TwoInstancesRunAtOnceOnTheirOwnPorts) {
  // GIVEN two emulators started together
  EmulatorProcess a(kEcho, kEcho, kEchoScenario), b(kEcho, kEcho, kEchoScenario);
  const auto pa = nlohmann::json::parse(a.first_line());
  const auto pb = nlohmann::json::parse(b.first_line());
  // THEN all four ports differ
  std::vector<std::string> all = {pa.at("table_port"), pa.at("imu_port"), pb.at("table_port"),
                                  pb.at("imu_port")};
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j) EXPECT_NE(all[i], all[j]);
  // AND each answers on its own port with what was sent to it
  const std::vector<std::uint8_t> ma(100, 0x11), mb(100, 0x22);
  const int fa = open_port(pa.at("imu_port")), fb = open_port(pb.at("imu_port"));
  ASSERT_GE(fa, 0);
  ASSERT_GE(fb, 0);
  EXPECT_TRUE(echo(fa, ma, std::chrono::seconds(5)) == ma);
  EXPECT_TRUE(echo(fb, mb, std::chrono::seconds(5)) == mb);
  close(fa);
  close(fb);
  // AND the end of standard input ends each
  a.close_stdin();
  b.close_stdin();
  EXPECT_EQ(a.wait_exit(std::chrono::seconds(3)), 0);
  EXPECT_EQ(b.wait_exit(std::chrono::seconds(3)), 0);
}

}  // namespace
