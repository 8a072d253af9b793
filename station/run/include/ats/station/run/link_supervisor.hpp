// link_supervisor.hpp — the instruments' links during a run: which is up,
// which is lost, and when to try to reopen a lost one (bounded back-off).
//
// The engine reports each sample's outcome per instrument (report) and asks,
// before each sample, for the reconnects that are due (heal). Drivers are
// only asked to reconnect(): the supervisor does not know whether the link is
// a serial line or TCP (transport-neutral). After a scanner reconnect the
// scan list is configured again; a failed configure counts as a failed attempt.
//
// A link is LOST when a call fails fatal (device hung up, port closed, not
// configured) or fails retryable kLostAfterFailures samples in a row (an
// instrument that went silent). While a link is lost the sampler leaves it
// alone, and the engine holds the run (suspended): the profile must not move
// on without the readings.
//
// Back-off: attempt n = 0, 1, 2, … after the loss at t_lost is due at
//     t_0 = t_lost,   t_n = t_{n-1} + backoff_delay_s(n)
//     backoff_delay_s(n) = min(reconnect_max_s, reconnect_min_s · 2^(n−1))
// so the first attempt is immediate and no two attempts are further apart
// than reconnect_max_s (plan [recovery]). Times are run-clock seconds.
#pragma once

#include "ats/station/instruments/positioner.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/thermal/error.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ats::station {

enum class Instrument { scanner, positioner };
const char* instrument_name(Instrument which);

struct BackoffPolicy {
  double reconnect_min_s = 2.0;
  double reconnect_max_s = 60.0;
};

/// Delay before attempt `attempt` (0 = the first, immediate), s; see the file comment.
double backoff_delay_s(int attempt, const BackoffPolicy& policy);

/// A link went down or came back.
struct LinkChange {
  Instrument which = Instrument::scanner;
  bool up = false;          ///< true: reopened
  double time_s = 0.0;      ///< run time of the change, s
  double down_for_s = 0.0;  ///< up: how long it was lost, s
  int attempts = 0;         ///< up: reconnect attempts it took
  std::string message;      ///< one line for the operator and the event
};

class LinkSupervisor {
 public:
  /// Consecutive retryable failures after which a link counts as lost.
  static constexpr int kLostAfterFailures = 3;

  /// `positioner` null when the plan has none. Instruments must outlive this.
  LinkSupervisor(Scanner& scanner, Positioner* positioner, ScanConfig scan_config, BackoffPolicy policy);
  LinkSupervisor(const LinkSupervisor&) = delete;             // drives the instruments' links
  LinkSupervisor& operator=(const LinkSupervisor&) = delete;

  /// The outcome of `which` in the sample at run time `t_s` (ok resets the
  /// failure count). Returns the change when this outcome loses the link.
  std::optional<LinkChange> report(Instrument which, const thermal::Status& outcome, double t_s);

  /// Reconnect every lost link whose attempt is due at `t_s`; returns the
  /// links that came back (and failed attempts do not produce a change).
  std::vector<LinkChange> heal(double t_s);

  bool up(Instrument which) const;
  bool all_up() const;
  /// "scanner link lost at 12.0 s: …" for every lost link, "; "-joined; "" when all up.
  std::string down_reason() const;
  /// Reconnect attempts made so far (all links).
  int attempts() const { return attempts_; }

 private:
  struct Link {
    bool up = true;
    int failures = 0;        ///< consecutive failed samples
    int attempt = 0;         ///< next reconnect attempt number
    double lost_at_s = 0.0;
    double next_attempt_s = 0.0;
    std::string why;         ///< the failure that lost it
    std::string last_attempt_error;
  };
  Link& link(Instrument which) { return which == Instrument::scanner ? scanner_link_ : positioner_link_; }
  const Link& link(Instrument which) const { return which == Instrument::scanner ? scanner_link_ : positioner_link_; }
  thermal::Status reopen(Instrument which);

  Scanner& scanner_;
  Positioner* positioner_;
  ScanConfig scan_config_;
  BackoffPolicy policy_;
  Link scanner_link_, positioner_link_;
  int attempts_ = 0;
};

}  // namespace ats::station
