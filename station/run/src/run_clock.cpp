#include "ats/station/run/run_clock.hpp"

#include "ats/thermal/sim_control.hpp"

#include <cmath>
#include <thread>

namespace ats::station {

namespace sc = thermal::sim_control;

namespace {
// Wall time to wait after a failed advance before the engine tries again
// (the link's own timeout has already been spent).
constexpr auto kFailedAdvanceBackoff = std::chrono::milliseconds(50);
}  // namespace

std::optional<RigTime> probe_rig_time(thermal::ModbusLink& link) {
  std::uint16_t regs[sc::kCount] = {};
  if (!link.read_registers(thermal::RegisterType::holding, sc::kBase, sc::kCount, regs, "sim control block"))
    return std::nullopt;
  // Later layouts only append registers: the fields read here keep their place.
  if (regs[sc::kBlockVersion - sc::kBase] < 1) return std::nullopt;
  RigTime t;
  const std::uint32_t ms = (static_cast<std::uint32_t>(regs[sc::kSimTimeMs - sc::kBase]) << 16) |
                           regs[sc::kSimTimeMs - sc::kBase + 1];
  t.sim_time_s = static_cast<double>(ms) / 1000.0;
  t.stepped = regs[sc::kMode - sc::kBase] == sc::kModeStepped;
  t.time_scale = regs[sc::kTimeScale - sc::kBase];
  return t;
}

RigSteppedClock::RigSteppedClock(const thermal::ModbusEndpoint& endpoint, const thermal::LinkConfig& link)
    : link_(endpoint, link) {}

thermal::Status RigSteppedClock::connect() {
  if (auto st = link_.connect(); !st) return st;
  auto t = probe_rig_time(link_);
  if (!t)
    return thermal::fatal("no simulator control block at " + link_.endpoint().to_string() +
                              " (stepped time needs the virtual rig: ats rig --stepped)");
  if (!t->stepped)
    return thermal::fatal("the rig at " + link_.endpoint().to_string() + " runs scaled time, not stepped");
  sim_ms_ = static_cast<std::uint64_t>(std::llround(t->sim_time_s * 1000.0));
  now_s_ = t->sim_time_s;
  return {};
}

void RigSteppedClock::wait_until_s(double deadline_s) {
  if (!(deadline_s > now_s_)) return;
  const auto target_ms = static_cast<std::uint64_t>(std::llround(deadline_s * 1000.0));
  if (target_ms <= sim_ms_) {  // below the wire's resolution: already there
    now_s_ = deadline_s;
    return;
  }
  std::uint64_t dt_ms = target_ms - sim_ms_;
  while (dt_ms > 0) {
    const auto chunk = static_cast<std::uint32_t>(std::min<std::uint64_t>(dt_ms, 0xFFFFFFFFu));
    const std::uint16_t regs[2] = {static_cast<std::uint16_t>(chunk >> 16), static_cast<std::uint16_t>(chunk & 0xFFFF)};
    auto st = link_.write_registers(sc::kAdvanceMs, 2, regs, "advance sim time");
    if (!st) {
      ++failed_;
      last_error_ = st.error().message;
      std::this_thread::sleep_for(kFailedAdvanceBackoff);
      return;  // time did not move; the caller sees now_s() < deadline
    }
    sim_ms_ += chunk;
    dt_ms -= chunk;
  }
  now_s_ = deadline_s;
}

RigScaledClock::RigScaledClock(double start_sim_s, double scale)
    : start_s_(start_sim_s), scale_(scale), epoch_(std::chrono::steady_clock::now()) {}

double RigScaledClock::now_s() const {
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - epoch_;
  return start_s_ + scale_ * wall.count();
}

void RigScaledClock::wait_until_s(double deadline_s) {
  const double wall_s = (deadline_s - start_s_) / scale_;
  std::this_thread::sleep_until(epoch_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(wall_s)));
}

}  // namespace ats::station
