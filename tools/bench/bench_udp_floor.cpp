#include "bench_udp_floor.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <vector>

#include "skein/process/process.hpp"

namespace skein::bench {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kReplyBytes = 1024;
constexpr int kWarmupSteps = 20;

// A UDP socket on 127.0.0.1, an ephemeral port; -1 on failure.
int loopbackSocket(int& port) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  const int buf = 4 << 20;  // the replies of a step arrive at once
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    close(fd);
    return -1;
  }
  port = ntohs(a.sin_port);
  return fd;
}

// A datagram within `timeout_ms`; its size, or -1.
ssize_t receive(int fd, std::vector<char>& buf, sockaddr_in* from, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  if (poll(&p, 1, timeout_ms) <= 0) return -1;
  socklen_t len = sizeof(sockaddr_in);
  return recvfrom(fd, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(from), from ? &len : nullptr);
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) close(fd);
  }
};

}  // namespace

void spin(double us) {
  const auto until = Clock::now() + std::chrono::nanoseconds(static_cast<long>(us * 1000));
  while (Clock::now() < until) {
  }
}

void waitAll(std::vector<process::Child>& children, std::chrono::milliseconds within) {
  const auto until = Clock::now() + within;
  for (process::Child& c : children)
    c.waitFor(std::max(std::chrono::milliseconds(0),
                       std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now())));
}

nlohmann::json floorRow(int n, double spin_us, int steps, const std::vector<double>& step_us) {
  std::vector<double> sorted = step_us;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (double v : step_us) mean += v / static_cast<double>(step_us.size());
  return {{"n", n},
          {"spin_us", spin_us},
          {"steps", steps},
          {"step_p50_us", sorted.empty() ? 0.0 : sorted[sorted.size() / 2]},
          {"step_p99_us", sorted.empty() ? 0.0 : sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)]},
          {"step_mean_us", mean}};
}

int runUdpEcho(int coordinator_port, double spin_us) {
  int port = 0;
  Fd s{loopbackSocket(port)};
  if (s.fd < 0) return 1;
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(static_cast<std::uint16_t>(coordinator_port));
  std::vector<char> buf(1 << 16), reply(kReplyBytes);
  sendto(s.fd, "hello", 5, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  for (;;) {
    const ssize_t n = receive(s.fd, buf, nullptr, 30000);
    if (n <= 1) return n == 1 ? 0 : 1;  // one byte: the end (a tick is at least 400)
    spin(spin_us);
    std::memcpy(reply.data(), buf.data(), sizeof(std::int64_t));  // the step it answers
    sendto(s.fd, reply.data(), reply.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  }
}

nlohmann::json measureUdpFloor(const std::string& self, int n, double spin_us, int steps) {
  int port = 0;
  Fd s{loopbackSocket(port)};
  if (s.fd < 0) return nullptr;
  std::vector<process::Child> echoes;  // killed and reaped on every way out
  for (int i = 0; i < n; ++i)
    echoes.push_back(process::spawn({self, "--udp-echo", std::to_string(port), "--udp-spin-us", std::to_string(spin_us)}));
  std::vector<sockaddr_in> peers(static_cast<std::size_t>(n));
  std::vector<char> buf(1 << 16);
  for (sockaddr_in& p : peers)
    if (receive(s.fd, buf, &p, 10000) <= 0) {
      spdlog::error("udp floor: {} echo processes did not all start", n);
      return nullptr;
    }
  const int tick_bytes = 160 * n + 400;
  std::vector<char> tick(static_cast<std::size_t>(tick_bytes));
  std::vector<double> step_us;
  for (std::int64_t k = 0; k < steps + kWarmupSteps; ++k) {
    std::memcpy(tick.data(), &k, sizeof k);
    const auto t0 = Clock::now();
    for (const sockaddr_in& p : peers)
      sendto(s.fd, tick.data(), tick.size(), 0, reinterpret_cast<const sockaddr*>(&p), sizeof p);
    for (int got = 0; got < n;) {
      if (receive(s.fd, buf, nullptr, 5000) <= 0) {
        spdlog::error("udp floor: a reply of step {} was lost", k);
        return nullptr;
      }
      std::int64_t step = -1;
      std::memcpy(&step, buf.data(), sizeof step);
      got += step == k ? 1 : 0;
    }
    if (k >= kWarmupSteps) step_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  for (const sockaddr_in& p : peers) sendto(s.fd, "q", 1, 0, reinterpret_cast<const sockaddr*>(&p), sizeof p);
  waitAll(echoes, std::chrono::seconds(2));
  nlohmann::json row = floorRow(n, spin_us, steps, step_us);
  row["tick_bytes"] = tick_bytes;
  row["reply_bytes"] = kReplyBytes;
  return row;
}

}  // namespace skein::bench
