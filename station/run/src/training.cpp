// training.cpp — the thermal-training rule and its decisions (equations in training.hpp).
#include "ats/station/run/training.hpp"

#include "ats/fit/stability.hpp"
#include "ats/input/enum_names.hpp"
#include "ats/input/number_text.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ats::station {

namespace {

std::string num(double v, const char* f = "%.3g") { return input::number_text(f, v); }

nlohmann::json opt(bool has, double v) { return has ? nlohmann::json(v) : nlohmann::json(nullptr); }

constexpr input::EnumNames<TrainingStatus, 3> kTrainingStatus{{
    {TrainingStatus::training, "training"},
    {TrainingStatus::settled, "settled"},
    {TrainingStatus::not_settled, "not_settled"},
}};

}  // namespace

std::string to_string(TrainingStatus status) { return std::string(input::name_of(kTrainingStatus, status, "?")); }

// bias_spread_ug = std_W(b)·1e6; sf_spread_ppm = std_W(K)/mean_W(K)·1e6 (sample std, n − 1).
TrainingSpread training_spread(const std::vector<CycleEstimate>& history, const TrainingConfig& config) {
  TrainingSpread s;
  const int n = std::max(config.last_n, 2);
  if (static_cast<int>(history.size()) < n) {
    s.n_used = static_cast<int>(history.size());
    s.first_cycle = history.empty() ? 0 : history.front().cycle;
    s.reason = std::to_string(history.size()) + " of last_n = " + std::to_string(n) + " cycles so far";
    return s;
  }
  const auto first = history.end() - n;
  s.n_used = n;
  s.first_cycle = first->cycle;
  std::vector<double> bias_ug, k1;
  for (auto it = first; it != history.end(); ++it) {
    if (!it->ok) {
      s.reason = "cycle " + std::to_string(it->cycle) + " has no estimate (" + it->error + ")";
      return s;
    }
    bias_ug.push_back(it->bias_tref_g * 1e6);
    k1.push_back(it->k1_tref_ma_per_g);
  }
  const fit::RunToRun rb = fit::run_to_run(bias_ug);
  const fit::RunToRun rk = fit::run_to_run(k1);
  if (!(std::abs(rk.mean) > 0.0)) {
    s.reason = "scale factor at T_ref is zero";
    return s;
  }
  s.evaluated = true;
  s.bias_spread_ug = rb.std_dev;
  s.sf_spread_ppm = rk.std_dev / std::abs(rk.mean) * 1e6;
  const bool bias_ok = s.bias_spread_ug <= config.bias_spread_limit_ug;
  const bool sf_ok = s.sf_spread_ppm <= config.sf_spread_limit_ppm;
  s.within_limits = bias_ok && sf_ok;
  if (!bias_ok) s.reason = "bias spread " + num(s.bias_spread_ug) + " µg > " + num(config.bias_spread_limit_ug) + " µg";
  if (!sf_ok)
    s.reason += (s.reason.empty() ? "" : "; ") + std::string("SF spread ") + num(s.sf_spread_ppm) + " ppm > " +
                num(config.sf_spread_limit_ppm) + " ppm";
  return s;
}

TrainingTracker::TrainingTracker(TrainingConfig config, std::vector<std::string> serials, int profile_cycles)
    : config_(config), serials_(std::move(serials)), profile_cycles_(profile_cycles), history_(serials_.size()) {}

CycleOutcome TrainingTracker::end_cycle(int cycle, std::vector<CycleEstimate> estimates, bool last_cycle) {
  if (cycle <= last_cycle_) throw std::invalid_argument("TrainingTracker: cycle " + std::to_string(cycle) +
                                                        " after cycle " + std::to_string(last_cycle_));
  if (finished_) throw std::invalid_argument("TrainingTracker: end_cycle after the final cycle");
  last_cycle_ = cycle;
  estimates.resize(serials_.size());
  std::vector<TrainingDecision> previous = latest_;
  latest_.clear();
  bool all_settled = true;
  for (std::size_t i = 0; i < serials_.size(); ++i) {
    CycleEstimate e = estimates[i];
    e.cycle = cycle;
    if (!e.ok && e.error.empty()) e.error = "no readings in this cycle";
    history_[i].push_back(e);
    TrainingDecision d;
    d.serial = serials_[i];
    d.cycle = cycle;
    d.estimate = e;
    d.spread = training_spread(history_[i], config_);
    d.settled_at_cycle = i < previous.size() ? previous[i].settled_at_cycle : 0;
    if (d.settled_at_cycle == 0 && d.spread.within_limits) d.settled_at_cycle = cycle;
    d.status = d.settled_at_cycle > 0 ? TrainingStatus::settled : TrainingStatus::training;
    all_settled = all_settled && d.status == TrainingStatus::settled;
    latest_.push_back(std::move(d));
  }
  CycleOutcome o;
  o.cycle = cycle;
  const bool at_max = cycle >= config_.max_cycles;
  if (all_settled && config_.stop_early) {
    o.stop = true;
    o.reason = "every unit settled by cycle " + std::to_string(cycle) + " (training.stop_early)";
  } else if (at_max) {
    o.stop = true;
    o.reason = "training.max_cycles = " + std::to_string(config_.max_cycles) + " reached";
  } else if (last_cycle || cycle >= profile_cycles_) {
    o.reason = "profile ends after cycle " + std::to_string(cycle) + " (profile.repeat_count = " +
               std::to_string(profile_cycles_) + ")";
  } else {
    o.reason = all_settled ? "every unit settled; training.stop_early = false: cycling on"
                           : "not every unit settled yet: cycling on";
  }
  o.final_cycle = o.stop || last_cycle || cycle >= profile_cycles_;
  o.concluded = o.stop;
  if (o.final_cycle) {
    finished_ = true;
    concluded_ = o.concluded;
    for (auto& d : latest_)
      if (d.status == TrainingStatus::training) d.status = TrainingStatus::not_settled;
  }
  o.devices = latest_;
  return o;
}

std::string training_decision_json(const TrainingDecision& d, const TrainingConfig& c) {
  const CycleEstimate& e = d.estimate;
  const TrainingSpread& s = d.spread;
  nlohmann::json j{
      {"type", "training_unit"},
      {"serial", d.serial},
      {"cycle", d.cycle},
      {"status", to_string(d.status)},
      {"settled", d.status == TrainingStatus::settled},
      {"settled_at_cycle", d.settled_at_cycle > 0 ? nlohmann::json(d.settled_at_cycle) : nlohmann::json(nullptr)},
      {"estimate_ok", e.ok},
      {"bias_tref_ug", opt(e.ok, e.bias_tref_g * 1e6)},
      {"bias_sigma_ug", opt(e.ok, e.bias_sigma_g * 1e6)},
      {"sf_tref_ma_per_g", opt(e.ok, e.k1_tref_ma_per_g)},
      {"sf_sigma_ppm", opt(e.ok && e.k1_tref_ma_per_g != 0.0, e.k1_sigma_ma_per_g / std::abs(e.k1_tref_ma_per_g) * 1e6)},
      {"samples", e.samples},
      {"window_first_cycle", s.first_cycle},
      {"n_used", s.n_used},
      {"last_n", c.last_n},
      {"evaluated", s.evaluated},
      {"bias_spread_ug", opt(s.evaluated, s.bias_spread_ug)},
      {"bias_limit_ug", c.bias_spread_limit_ug},
      {"sf_spread_ppm", opt(s.evaluated, s.sf_spread_ppm)},
      {"sf_limit_ppm", c.sf_spread_limit_ppm},
      {"within_limits", s.within_limits},
      {"reason", e.ok ? s.reason : e.error},
  };
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string cycle_outcome_json(const CycleOutcome& o, const TrainingConfig& c) {
  nlohmann::json settled = nlohmann::json::array(), training = nlohmann::json::array(),
                 not_settled = nlohmann::json::array();
  for (const auto& d : o.devices) {
    auto& list = d.status == TrainingStatus::settled ? settled
                 : d.status == TrainingStatus::training ? training
                                                        : not_settled;
    list.push_back(d.serial);
  }
  nlohmann::json j{{"type", "training_cycle"}, {"cycle", o.cycle},           {"max_cycles", c.max_cycles},
                   {"last_n", c.last_n},       {"stop_early", c.stop_early}, {"stop", o.stop},
                   {"final", o.final_cycle},   {"concluded", o.concluded},   {"reason", o.reason},
                   {"settled", settled},
                   {"training", training},     {"not_settled", not_settled}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string format_training_line(const TrainingDecision& d, const TrainingConfig& c) {
  std::string s = d.serial + " cycle " + std::to_string(d.cycle) + ": ";
  if (!d.estimate.ok) {
    s += "no estimate (" + d.estimate.error + ")";
  } else if (!d.spread.evaluated) {
    s += "bias " + num(d.estimate.bias_tref_g * 1e6, "%.1f") + " µg, SF " +
         num(d.estimate.k1_tref_ma_per_g, "%.6f") + " mA/g; " + d.spread.reason;
  } else {
    s += "bias spread " + num(d.spread.bias_spread_ug) + " µg " +
         (d.spread.bias_spread_ug <= c.bias_spread_limit_ug ? "≤ " : "> ") + num(c.bias_spread_limit_ug) +
         ", SF spread " + num(d.spread.sf_spread_ppm) + " ppm " +
         (d.spread.sf_spread_ppm <= c.sf_spread_limit_ppm ? "≤ " : "> ") + num(c.sf_spread_limit_ppm);
  }
  switch (d.status) {
    case TrainingStatus::settled: s += " → ready (settled at cycle " + std::to_string(d.settled_at_cycle) + ")"; break;
    case TrainingStatus::training: s += " → training"; break;
    case TrainingStatus::not_settled:
      s += " → NOT SETTLED within " + std::to_string(d.cycle) + " cycle(s)";
      break;
  }
  return s;
}

}  // namespace ats::station
