// link_supervisor.cpp — lost instrument links and their bounded back-off (link_supervisor.hpp).
#include "ats/station/run/link_supervisor.hpp"

#include "ats/input/number_text.hpp"

#include <algorithm>
#include <cmath>

namespace ats::station {

namespace {
std::string secs(double s) { return input::number_text("%.1f s", s); }
}  // namespace

const char* instrument_name(Instrument which) { return which == Instrument::scanner ? "scanner" : "positioner"; }

double backoff_delay_s(int attempt, const BackoffPolicy& p) {
  if (attempt <= 0) return 0.0;
  // min · 2^(n−1), computed without overflow for large n.
  const double doubled = p.reconnect_min_s * std::ldexp(1.0, std::min(attempt - 1, 60));
  return std::min(p.reconnect_max_s, doubled);
}

LinkSupervisor::LinkSupervisor(Scanner& scanner, Positioner* positioner, ScanConfig scan_config, BackoffPolicy policy)
    : scanner_(scanner), positioner_(positioner), scan_config_(std::move(scan_config)), policy_(policy) {}

std::optional<LinkChange> LinkSupervisor::report(Instrument which, const thermal::Status& outcome, double t_s) {
  if (which == Instrument::positioner && !positioner_) return std::nullopt;
  Link& l = link(which);
  if (!l.up) return std::nullopt;  // already lost: heal() owns it now
  if (outcome) {
    l.failures = 0;
    return std::nullopt;
  }
  ++l.failures;
  const bool lost = thermal::kind_of(outcome) == thermal::OutcomeKind::fatal || l.failures >= kLostAfterFailures;
  if (!lost) return std::nullopt;
  l.up = false;
  l.lost_at_s = t_s;
  l.attempt = 0;
  l.next_attempt_s = t_s;  // the first attempt is immediate
  l.why = outcome.error().message;
  l.last_attempt_error.clear();
  LinkChange c;
  c.which = which;
  c.up = false;
  c.time_s = t_s;
  c.message = std::string(instrument_name(which)) + " link lost at " + secs(t_s) + ": " + l.why +
              "; reconnecting (back-off " + secs(policy_.reconnect_min_s) + " doubling to " +
              secs(policy_.reconnect_max_s) + ")";
  return c;
}

thermal::Status LinkSupervisor::reopen(Instrument which) {
  if (which == Instrument::positioner) return positioner_->reconnect();
  if (auto st = scanner_.reconnect(); !st) return st;
  return scanner_.configure(scan_config_);
}

std::vector<LinkChange> LinkSupervisor::heal(double t_s) {
  std::vector<LinkChange> out;
  for (Instrument which : {Instrument::scanner, Instrument::positioner}) {
    if (which == Instrument::positioner && !positioner_) continue;
    Link& l = link(which);
    if (l.up || t_s < l.next_attempt_s) continue;
    ++attempts_;
    const int attempt = ++l.attempt;
    if (auto st = reopen(which); !st) {
      l.last_attempt_error = st.error().message;
      l.next_attempt_s = t_s + backoff_delay_s(attempt, policy_);
      continue;
    }
    LinkChange c;
    c.which = which;
    c.up = true;
    c.time_s = t_s;
    c.down_for_s = t_s - l.lost_at_s;
    c.attempts = attempt;
    c.message = std::string(instrument_name(which)) + " link restored after " + secs(c.down_for_s) + " (" +
                std::to_string(attempt) + (attempt == 1 ? " reconnect attempt)" : " reconnect attempts)");
    l = Link{};
    out.push_back(c);
  }
  return out;
}

bool LinkSupervisor::up(Instrument which) const {
  if (which == Instrument::positioner && !positioner_) return true;
  return link(which).up;
}

bool LinkSupervisor::all_up() const { return up(Instrument::scanner) && up(Instrument::positioner); }

std::string LinkSupervisor::down_reason() const {
  std::string out;
  for (Instrument which : {Instrument::scanner, Instrument::positioner}) {
    if (up(which)) continue;
    const Link& l = link(which);
    if (!out.empty()) out += "; ";
    out += std::string(instrument_name(which)) + " link lost at " + secs(l.lost_at_s) + ": " + l.why;
    if (!l.last_attempt_error.empty())
      out += " (" + std::to_string(l.attempt) + " reconnect attempt(s), last: " + l.last_attempt_error + ")";
  }
  return out;
}

}  // namespace ats::station
