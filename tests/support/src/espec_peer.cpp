#include "ats/test/espec_peer.hpp"

#include "ats/test/files.hpp"
#include "ats/test/json_lines.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace ats::test {

EspecPeer::EspecPeer(Child child, std::string device, std::filesystem::path log)
    : child_(std::move(child)), device_(std::move(device)), log_(std::move(log)) {}

std::unique_ptr<EspecPeer> EspecPeer::start(const std::filesystem::path& dir, const EspecPeerOptions& o) {
  const auto log = dir / "espec-peer-writes.jsonl";
  std::vector<std::string> args = {(source_dir() / "tests/python/espec_peer.py").string(),
                                   "--dir", dir.string(),
                                   "--setpoint", std::to_string(o.setpoint_c),
                                   "--mode", o.mode,
                                   "--not-ready-every", std::to_string(o.not_ready_every),
                                   "--time-scale", std::to_string(o.time_scale),
                                   "--log", log.string()};
  if (o.fahrenheit) args.push_back("--fahrenheit");
  if (o.ignore_setpoint) args.push_back("--ignore-setpoint");
  SpawnOptions so;
  so.stdout_path = dir / "espec-peer.out";
  so.stderr_path = dir / "espec-peer.err";
  Child child = Child::spawn("/usr/bin/python3", args, so);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < until) {
    if (auto ready = last_json_line_where(child.stdout_text(), "type", "peer_ready"))
      return std::unique_ptr<EspecPeer>(new EspecPeer(std::move(child), ready->at("device").get<std::string>(), log));
    if (!child.running()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw std::runtime_error("the ESPEC peer did not start: " + child.stdout_text() + child.stderr_text());
}

void EspecPeer::panel_standby() { child_.signal(SIGUSR1); }

std::vector<EspecPeerWrite> EspecPeer::writes() const {
  std::vector<EspecPeerWrite> out;
  std::ifstream in(log_);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line);
    out.push_back({j.at("t_s").get<double>(), j.at("command").get<std::string>(), j.at("setpoint_c").get<double>(),
                   j.at("mode").get<std::string>()});
  }
  return out;
}

}  // namespace ats::test
