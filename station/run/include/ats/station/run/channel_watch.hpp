// channel_watch.hpp — which scanner channels keep failing, sample after
// sample, told once per streak (pure logic, no I/O).
//
// A channel faulted after its retries (RunSample::channel_faults) starts a
// STREAK: one notice "channel 103 (E2E-0002 output) faulted at sample 12: …;
// its readings are recorded as missing". When it reads again, one notice
// "channel 103 reading again at sample 40 after 28 missing sample(s) (12–39)".
// A loose cable that fails every sample for hours is two events, not thousands.
#pragma once

#include "ats/station/run/run_sample.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ats::station {

struct ChannelNotice {
  int channel = 0;
  bool faulted = false;            ///< true: a streak began; false: it ended
  std::uint64_t first_sample = 0;  ///< first sample of the streak
  std::uint64_t missing = 0;       ///< ended: samples of the streak
  std::string message;
  std::string detail_json;         ///< {"channel":…,"uses":…,"first_sample":…,"missing_samples":…}
};

class ChannelWatch {
 public:
  /// `uses[channel]`: what the channel reads, e.g. "E2E-0002 output", "fixture".
  explicit ChannelWatch(std::map<int, std::string> uses) : uses_(std::move(uses)) {}
  /// The plan's channels and what each reads.
  static std::map<int, std::string> uses_of(const Plan& plan);

  /// Sample `k` was taken with `faults` (duplicates allowed: one per position).
  /// `scanned`: false when the scanner was not asked (its link is lost): streaks
  /// neither begin nor end then. Returns the notices of this sample.
  std::vector<ChannelNotice> update(std::uint64_t k, const std::vector<ChannelFault>& faults, bool scanned);

 private:
  struct Streak {
    std::uint64_t first = 0;
    std::uint64_t count = 0;
  };
  std::map<int, std::string> uses_;
  std::map<int, Streak> open_;
};

}  // namespace ats::station
