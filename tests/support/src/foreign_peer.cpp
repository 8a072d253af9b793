#include "ats/test/foreign_peer.hpp"

#include "ats/test/files.hpp"
#include "ats/test/json_lines.hpp"
#include "ats/thermal/register_map_codec.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace ats::test {
namespace {
// The peer's private block (tests/python/f4t_peer.py).
constexpr int kAdvanceMs = 6000, kSimTimeMs = 6002, kFixture = 6004, kPanel = 6006;
constexpr auto kReadyWait = std::chrono::seconds(20);
}  // namespace

ForeignPeer::ForeignPeer(Child child, int port, std::filesystem::path log)
    : child_(std::move(child)), port_(port), log_(std::move(log)) {
  thermal::LinkConfig c;
  c.response_timeout_ms = 5000;  // a loaded machine; the peer answers in about a millisecond
  c.retries = 0;                 // an advance must never be repeated
  link_ = std::make_unique<thermal::ModbusLink>(endpoint(), c);
  if (auto st = link_->connect(); !st) throw std::runtime_error("foreign peer: " + st.error().message);
}

std::unique_ptr<ForeignPeer> ForeignPeer::start(const std::filesystem::path& dir, const ForeignPeerOptions& o) {
  const auto log = dir / "peer-writes.jsonl";
  SpawnOptions so;
  so.stdout_path = dir / "peer.out";
  so.stderr_path = dir / "peer.err";
  Child child = Child::spawn("/usr/bin/python3",
                             {(source_dir() / "tests/python/f4t_peer.py").string(), "--word-order", o.word_order,
                              "--air", std::to_string(o.air_c), "--setpoint", std::to_string(o.setpoint_c), "--mode",
                              std::to_string(o.mode), "--log", log.string()},
                             so);
  const auto until = std::chrono::steady_clock::now() + kReadyWait;
  while (std::chrono::steady_clock::now() < until) {
    if (auto ready = last_json_line_where(child.stdout_text(), "type", "peer_ready"))
      return std::unique_ptr<ForeignPeer>(new ForeignPeer(std::move(child), ready->at("port").get<int>(), log));
    if (!child.running()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw std::runtime_error("the pymodbus peer did not start: " + child.stdout_text() + child.stderr_text());
}

thermal::ModbusEndpoint ForeignPeer::endpoint() const { return thermal::ModbusEndpoint::tcp("127.0.0.1", port_, 1); }

void ForeignPeer::advance_s(double dt_s) {
  std::uint16_t w[2];
  thermal::split_u32(static_cast<std::uint32_t>(std::llround(dt_s * 1000.0)), thermal::WordOrder::big, w);
  if (auto st = link_->write_registers(kAdvanceMs, 2, w, "peer advance"); !st)
    throw std::runtime_error(st.error().message);
}

double ForeignPeer::sim_time_s() {
  std::uint16_t w[2];
  if (auto st = link_->read_registers(thermal::RegisterType::holding, kSimTimeMs, 2, w, "peer time"); !st)
    throw std::runtime_error(st.error().message);
  return thermal::join_u32(w, thermal::WordOrder::big) / 1000.0;
}

double ForeignPeer::fixture_temp_c() {
  std::uint16_t w[2];
  if (auto st = link_->read_registers(thermal::RegisterType::holding, kFixture, 2, w, "peer fixture"); !st)
    throw std::runtime_error(st.error().message);
  return static_cast<double>(std::bit_cast<float>(thermal::join_u32(w, thermal::WordOrder::big)));
}

void ForeignPeer::set_panel(int panel) {
  const auto v = static_cast<std::uint16_t>(panel);
  if (auto st = link_->write_registers(kPanel, 1, &v, "peer panel"); !st) throw std::runtime_error(st.error().message);
}

std::vector<PeerWrite> ForeignPeer::writes() const {
  std::vector<PeerWrite> out;
  std::error_code ec;
  if (!std::filesystem::exists(log_, ec)) return out;
  for (const auto& j : json_lines(read_file(log_)))
    out.push_back({j.at("t_s").get<double>(), j.at("register").get<std::string>(), j.at("value").get<double>()});
  return out;
}

std::vector<PeerWrite> ForeignPeer::setpoint_writes() const {
  std::vector<PeerWrite> out;
  for (const auto& w : writes())
    if (w.reg == "setpoint") out.push_back(w);
  return out;
}

}  // namespace ats::test
