// channel_watch.cpp — faulted-channel streaks (channel_watch.hpp).
#include "ats/station/run/channel_watch.hpp"

#include <nlohmann/json.hpp>

#include <set>

namespace ats::station {

std::map<int, std::string> ChannelWatch::uses_of(const Plan& plan) {
  std::map<int, std::string> uses;
  auto add = [&](int ch, const std::string& what) {
    auto& u = uses[ch];
    u += (u.empty() ? "" : ", ") + what;
  };
  for (const auto& d : plan.devices) {
    add(d.output_channel, d.serial + " output");
    if (d.temp_channel) add(*d.temp_channel, d.serial + " temperature");
  }
  if (plan.fixture_channel) add(*plan.fixture_channel, "fixture temperature");
  return uses;
}

std::vector<ChannelNotice> ChannelWatch::update(std::uint64_t k, const std::vector<ChannelFault>& faults, bool scanned) {
  std::vector<ChannelNotice> out;
  if (!scanned) return out;
  std::set<int> now;
  for (const auto& f : faults) {
    if (!now.insert(f.channel).second) continue;
    auto [it, fresh] = open_.try_emplace(f.channel, Streak{k, 0});
    ++it->second.count;
    if (!fresh) continue;
    const std::string uses = uses_.count(f.channel) ? uses_.at(f.channel) : "unused";
    ChannelNotice n;
    n.channel = f.channel;
    n.faulted = true;
    n.first_sample = k;
    n.message = "channel " + std::to_string(f.channel) + " (" + uses + ") faulted at sample " + std::to_string(k) +
                ": " + f.message + "; its readings are recorded as missing until it reads again";
    n.detail_json = nlohmann::json{{"channel", f.channel}, {"uses", uses}, {"first_sample", k}}.dump();
    out.push_back(n);
  }
  for (auto it = open_.begin(); it != open_.end();) {
    if (now.count(it->first)) {
      ++it;
      continue;
    }
    const std::string uses = uses_.count(it->first) ? uses_.at(it->first) : "unused";
    ChannelNotice n;
    n.channel = it->first;
    n.faulted = false;
    n.first_sample = it->second.first;
    n.missing = it->second.count;
    n.message = "channel " + std::to_string(it->first) + " (" + uses + ") reading again at sample " +
                std::to_string(k) + " after " + std::to_string(n.missing) + " missing sample(s) (" +
                std::to_string(n.first_sample) + "–" + std::to_string(k - 1) + ")";
    n.detail_json = nlohmann::json{{"channel", it->first},
                                   {"uses", uses},
                                   {"first_sample", n.first_sample},
                                   {"missing_samples", n.missing}}
                        .dump();
    out.push_back(n);
    it = open_.erase(it);
  }
  return out;
}

}  // namespace ats::station
