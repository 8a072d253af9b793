#include "ats/station/run/engine.hpp"

#include "ats/station/run/chamber_policy.hpp"
#include "ats/station/run/channel_watch.hpp"
#include "ats/station/run/link_supervisor.hpp"
#include "ats/station/run/run_clock.hpp"
#include "ats/station/run/suspension_policy.hpp"
#include "ats/station/run/training_session.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <stdexcept>

namespace ats::station {

namespace {
using thermal::RunPhase;
using S = RunState;

// Device-temperature rate for the operator: slope over this window, s.
constexpr double kRateWindow_s = 120.0;
// Slice of a real-time wait before operator requests are looked at, s.
constexpr double kRealTimeSlice_s = 0.2;

std::string fmt_c(double c) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f °C", c);
  return b;
}

std::string segment_label(const thermal::PlannedSegment& s) {
  if (!s.spec.label.empty()) return s.spec.label;
  return std::string(thermal::segment_kind_name(s.spec.kind)) +
         (s.spec.kind == thermal::SegmentKind::hold ? " at " : " to ") + fmt_c(s.to_temp_c);
}

db::EventKind event_kind_for(const std::string& runner_kind) {
  if (runner_kind == "link_error" || runner_kind == "outage_start" || runner_kind == "bad_reading" ||
      runner_kind == "safe_state" || runner_kind == "stopped" || runner_kind == "mode_lost" ||
      runner_kind == "mode_restore_failed" || runner_kind == "alarm" || runner_kind == "stop_failed" ||
      runner_kind == "exit_hold_failed")
    return db::EventKind::fault;
  if (runner_kind == "limit_clip" || runner_kind == "soak_timeout") return db::EventKind::warning;
  return db::EventKind::info;
}
}  // namespace

struct RunEngine::Impl {
  RunEngine& e;
  thermal::Timeline full;            // the plan's timeline (for labels and resume)
  thermal::Timeline timeline;        // what this process runs
  std::vector<int> origin;           // timeline segment -> full timeline segment
  ProfileClock profile_clock;
  std::unique_ptr<thermal::ProfileRunner> runner;
  std::unique_ptr<DeadlineScheduler> scheduler;
  std::unique_ptr<Sampler> sampler;
  std::unique_ptr<LinkSupervisor> links;     // lost instrument links and their reconnects
  std::unique_ptr<ChannelWatch> channels;    // faulted-channel streaks
  SuspensionPolicy policy;
  std::vector<DeviceData> devices;
  std::uint64_t samples = 0, samples_before = 0, suspensions = 0, last_k = 0;
  bool have_k = false;
  std::optional<double> dut_c;       // latest device temperature used by the cascade
  std::optional<thermal::ChamberReading> chamber;  // latest good reading
  bool chamber_fresh = false;        // `chamber` was read in the latest sample
  bool chamber_left = false;         // the exit hold was driven (once per run)
  std::deque<std::pair<double, double>> dut_history;  // (run time, °C)
  std::optional<double> paused_at_s;
  bool pause_pending = false;        // pause asked while suspended
  bool scan_failing = false;
  double slice_s = 0.0;
  std::unique_ptr<TrainingSession> training;  // plans with [training] only

  explicit Impl(RunEngine& engine)
      : e(engine),
        profile_clock(engine.clock_),
        policy(SuspensionLimits{engine.plan_.recovery.max_suspensions_per_hour, engine.plan_.recovery.recover_within_s}) {}

  double now_s() const { return e.clock_.now_s() - e.options_.epoch_s; }

  void message(const std::string& line) {
    if (e.options_.on_message) e.options_.on_message(line);
  }
  void event(db::EventKind kind, const std::string& msg, const std::string& detail = {}) {
    e.recorder_.record_event(now_s(), kind, msg, detail);
  }

  // The event, message and callback of the transition just made.
  void announce(const std::string& reason) {
    const Transition& t = e.machine_.history().back();
    e.state_.store(t.to);
    // In force while paused, asked for while suspended, and at the stop of a paused run.
    const bool operator_pause = t.to == S::paused || pause_pending || (is_terminal(t.to) && t.from == S::paused);
    event(db::EventKind::state, std::string(to_string(t.to)) + ": " + reason,
          nlohmann::json{{"from", to_string(t.from)}, {"to", to_string(t.to)}, {"operator_pause", operator_pause}}.dump());
    message(std::string(to_string(t.to)) + ": " + reason);
    if (!is_terminal(t.to)) {
      if (auto st = e.recorder_.record_status(t.to, reason); !st) message("store: " + st.error().message);
    }
    if (e.options_.on_state) e.options_.on_state(t);
    publish_progress();
  }

  void go(S to, const std::string& reason) {
    e.machine_.transition(to, reason, now_s());
    announce(reason);
  }

  // Back to the state the run was in before the pause / suspension.
  void resume_active(const std::string& reason) {
    e.machine_.resume(reason, now_s());
    announce(reason);
  }

  std::optional<double> rate_c_per_min() const {
    if (dut_history.size() < 2) return std::nullopt;
    const auto& [t0, c0] = dut_history.front();
    const auto& [t1, c1] = dut_history.back();
    if (t1 - t0 <= 0.0) return std::nullopt;
    return (c1 - c0) / (t1 - t0) * 60.0;
  }

  ProgressSnapshot snapshot() const {
    ProgressSnapshot p;
    p.run_guid = e.options_.run_id;
    p.run_id = e.options_.run_row_id;
    p.state = std::string(to_string(e.machine_.state()));
    if (runner) {
      const auto& rs = runner->state();
      if (rs.segment_index >= 0 && rs.segment_index < static_cast<int>(timeline.segments.size())) {
        const auto& seg = full.segments.at(static_cast<std::size_t>(origin.at(static_cast<std::size_t>(rs.segment_index))));
        p.segment = seg.index_in_cycle + 1;
        p.cycle = seg.cycle;
        p.segment_label = segment_label(seg);
      }
      if (std::isfinite(rs.remaining_s)) p.eta_s = rs.remaining_s;
    }
    p.segment_count = full.segments_per_cycle;
    p.cycle_count = full.repeat_count;
    if (chamber && chamber_fresh) p.air_temp_c = chamber->air_temp_c;
    p.dut_temp_c = dut_c;
    p.rate_c_per_min = rate_c_per_min();
    p.samples = samples_before + samples;
    p.missed_deadlines = scheduler ? scheduler->missed_count() : 0;
    p.time_s = now_s();
    return p;
  }

  void publish_progress() {
    if (e.options_.on_progress) e.options_.on_progress(snapshot());
  }

  // ---- preparing / connecting ---------------------------------------------
  bool prepare() {
    go(S::preparing, e.options_.resume ? "resuming run " + e.options_.run_id : "plan " + e.plan_.path.string());
    const double need_s = scan_duration_s(e.plan_);
    if (need_s > e.plan_.interval_s) {
      char b[200];
      std::snprintf(b, sizeof b, "sampling interval %.3g s is shorter than one sample (%.3g s: positions × scan of %zu channels at %.3g PLC)",
                    e.plan_.interval_s, need_s, e.plan_.scanner.channels.size(), e.plan_.scanner.nplc);
      go(S::aborted, b);
      return false;
    }
    auto tl = thermal::build_timeline(e.plan_.profile, e.plan_.limits);
    if (!tl) {
      go(S::aborted, "profile: " + tl.error().message);
      return false;
    }
    full = tl.value();
    devices.resize(e.plan_.devices.size());
    if (e.plan_.training) training = std::make_unique<TrainingSession>(e.plan_, e.options_.resume.has_value());
    for (std::size_t i = 0; i < devices.size(); ++i) devices[i].serial = e.plan_.devices[i].serial;
    if (e.options_.resume) {
      const ResumePoint& r = *e.options_.resume;
      samples_before = r.samples_before;
      for (std::size_t i = 0; i < devices.size() && i < r.prior.size(); ++i) devices[i].readings = r.prior[i].readings;
    }
    return true;
  }

  bool connect() {
    go(S::connecting, "chamber " + e.io_.chamber->endpoint() + ", scanner " + e.io_.scanner->endpoint());
    if (auto st = e.io_.scanner->configure(Sampler::scan_config(e.plan_)); !st) {
      go(S::aborted, "scanner configuration: " + st.error().message);
      return false;
    }
    auto r = e.io_.chamber->read();
    if (!r) {
      go(S::aborted, "chamber: " + r.error().message);
      return false;
    }
    chamber = r.value();
    if (e.io_.positioner) {
      auto a = e.io_.positioner->angle_deg();
      if (!a) {
        go(S::aborted, "positioner: " + a.error().message);
        return false;
      }
    }
    sampler = std::make_unique<Sampler>(e.plan_, *e.io_.scanner, e.io_.positioner, e.clock_);
    links = std::make_unique<LinkSupervisor>(
        *e.io_.scanner, e.io_.positioner, Sampler::scan_config(e.plan_),
        BackoffPolicy{e.plan_.recovery.reconnect_min_s, e.plan_.recovery.reconnect_max_s});
    channels = std::make_unique<ChannelWatch>(ChannelWatch::uses_of(e.plan_));
    return true;
  }

  // ---- the profile ----------------------------------------------------------
  bool start_profile() {
    double start_temp_c = full.start_temp_c;
    if (e.options_.resume) {
      // Present device temperature: one sample's worth of scan (not recorded).
      RunSample probe;
      (void)sampler->take(probe);
      update_dut(probe, 0.0);
      start_temp_c = dut_c.value_or(chamber->has_product_temp ? chamber->product_temp_c : chamber->air_temp_c);
      start_temp_c = std::clamp(start_temp_c, e.plan_.limits.min_dut_temp_c, e.plan_.limits.max_dut_temp_c);
      auto tl = remaining_timeline(e.plan_, e.options_.resume->segment_index, e.options_.resume->segment_elapsed_s,
                                   start_temp_c, origin);
      if (!tl) {
        go(S::aborted, "resume: " + tl.error().message);
        return false;
      }
      timeline = tl.value();
      dut_history.clear();
    } else {
      timeline = full;
      origin.resize(full.segments.size());
      for (std::size_t i = 0; i < origin.size(); ++i) origin[i] = static_cast<int>(i);
    }
    profile_clock.add_offset_s(e.options_.epoch_s);
    runner = std::make_unique<thermal::ProfileRunner>(
        *e.io_.chamber, profile_clock, timeline, e.plan_.limits, runner_config_for(e.plan_),
        // While an instrument link is lost the device temperature is not known:
        // the runner holds the profile (safe state) until it is back.
        [this]() -> std::optional<double> { return links->all_up() ? dut_c : std::nullopt; },
        [this](const thermal::ThermalEvent& ev) {
          event(event_kind_for(ev.kind), ev.message, nlohmann_detail(ev.kind));
          if (event_kind_for(ev.kind) != db::EventKind::info) message(ev.kind + ": " + ev.message);
        });
    const std::uint64_t first = e.options_.resume ? e.options_.resume->next_sample : 0;
    scheduler = std::make_unique<DeadlineScheduler>(e.clock_, e.options_.epoch_s, e.plan_.interval_s, first);
    if (e.options_.resume) {
      go(S::running, "continuing at sample " + std::to_string(first) + ", devices at " + fmt_c(start_temp_c));
      if (e.options_.resume->paused) {
        go(S::paused, "operator pause in force when the run stopped; chamber holds its setpoint");
        paused_at_s = now_s();
      }
    } else {
      go(S::preconditioning, "bringing the devices to " + fmt_c(full.start_temp_c));
    }
    return true;
  }

  static std::string nlohmann_detail(const std::string& kind) { return "{\"runner_event\":\"" + kind + "\"}"; }

  void update_dut(const RunSample& s, double t_s) {
    std::optional<double> v = s.fixture_temp_c;
    if (!v) {
      double sum = 0.0;
      int n = 0;
      for (const auto& r : s.readings)
        if (r.temp_c && e.plan_.devices[static_cast<std::size_t>(r.device_index)].temp_channel) {
          sum += *r.temp_c;
          ++n;
        }
      if (n > 0) v = sum / n;
    }
    dut_c = v;
    if (v) {
      dut_history.emplace_back(t_s, *v);
      while (dut_history.size() > 2 && dut_history.front().first < t_s - kRateWindow_s) dut_history.pop_front();
    }
  }

  void follow_runner() {
    const auto& rs = runner->state();
    const S st = e.machine_.state();
    switch (rs.phase) {
      case RunPhase::safe_state:
        if (st != S::suspended) {
          ++suspensions;
          const std::string lost = links->down_reason();
          go(S::suspended, lost.empty() ? rs.safe_reason : lost + " (" + rs.safe_reason + ")");
          const bool fatal = rs.safe_reason.rfind("fatal", 0) == 0;
          const auto too_many = policy.on_suspended(now_s());
          if (fatal || !e.plan_.safe_state.resume_when_clear)
            abort_run(fatal ? "fatal chamber fault, no resume: " + rs.safe_reason
                            : "safe_state.resume_when_clear = false: " + rs.safe_reason);
          else if (too_many)
            abort_run(*too_many);
        } else if (auto too_long = policy.check(now_s())) {
          abort_run(*too_long + ": " + (links->all_up() ? rs.safe_reason : links->down_reason()));
        }
        break;
      case RunPhase::stopped: abort_run("chamber stopped in safe state: " + rs.safe_reason); break;
      case RunPhase::completed: go(S::finishing, "profile complete"); break;
      case RunPhase::running:
      case RunPhase::preconditioning: {
        const S want = rs.phase == RunPhase::running ? S::running : S::preconditioning;
        if (st == S::suspended) {
          const std::string cleared = "condition cleared" + suspension_length();
          policy.on_cleared(now_s());
          if (pause_pending) {
            pause_pending = false;
            go(S::paused, cleared + "; operator pause still in force");
            paused_at_s = now_s();
          } else {
            resume_active(cleared);  // the state the run was in
            if (e.machine_.state() == S::preconditioning && want == S::running)
              go(S::running, "devices at the start temperature");
          }
        } else if (st == S::preconditioning && want == S::running) {
          go(S::running, "devices at the start temperature");
        }
        break;
      }
      case RunPhase::exit_hold:
      case RunPhase::not_started: break;
    }
  }

  std::string suspension_length() const {
    const auto since = policy.suspended_since_s();
    if (!since) return "";
    char b[96];
    std::snprintf(b, sizeof b, " after %.1f s (suspended at %.1f s)", now_s() - *since, *since);
    return b;
  }

  // ---- operator and terminal actions ---------------------------------------
  // Leave the chamber in the hold for `cause` (chamber_policy.hpp), once per run.
  void leave_chamber(ExitCause cause) {
    if (!runner || chamber_left) return;
    chamber_left = true;
    const double final_c = timeline.segments.empty() ? full.start_temp_c : timeline.segments.back().to_temp_c;
    const ExitPlan exit = exit_plan_for(e.plan_, runner->state(), final_c, cause);
    const auto wait_period = [this] {  // one control period on the engine's clock, in request-aware slices
      const double until_s = e.clock_.now_s() + e.plan_.interval_s;
      while (e.clock_.now_s() < until_s && !requests_pending())
        e.clock_.wait_until_s(std::min(until_s, e.clock_.now_s() + slice_s));
    };
    (void)drive_exit_hold(*runner, *e.io_.chamber, e.plan_, exit, wait_period,
                          [this] { return e.abort_.load() || e.interrupt_.load(); },
                          [this](bool fault, const std::string& m) {
                            event(fault ? db::EventKind::fault : db::EventKind::info, m);
                            if (fault) message(m);
                          });
  }

  void abort_run(const std::string& reason) {
    // Said when decided: the exit hold that follows can take minutes at the plan's rate.
    event(db::EventKind::warning, "aborting: " + reason + "; the chamber goes to its exit hold first");
    leave_chamber(ExitCause::abort);
    go(S::aborted, reason);
  }

  void handle_requests() {
    const S st = e.machine_.state();
    if (e.abort_.exchange(false)) {
      event(db::EventKind::operator_action, "abort requested");
      abort_run("operator abort");
      return;
    }
    if (e.interrupt_.exchange(false)) {
      event(db::EventKind::operator_action, "stop requested (run left resumable)");
      leave_chamber(ExitCause::stop);
      go(S::interrupted, "operator stop; resume with ats run --resume " + e.options_.run_id);
      return;
    }
    if (e.pause_.exchange(false)) {
      event(db::EventKind::operator_action, "pause requested");
      if (is_active(st)) {
        go(S::paused, "operator pause; chamber holds its setpoint");
        paused_at_s = now_s();
      } else if (st == S::suspended) {
        pause_pending = true;
      } else {
        event(db::EventKind::operator_action, "pause ignored in state " + std::string(to_string(st)));
      }
    }
    if (e.resume_.exchange(false)) {
      event(db::EventKind::operator_action, "resume requested");
      if (e.machine_.state() == S::paused) {
        profile_clock.add_offset_s(now_s() - *paused_at_s);
        paused_at_s.reset();
        resume_active("operator resume");
      } else if (e.machine_.state() == S::suspended && pause_pending) {
        pause_pending = false;
      } else {
        event(db::EventKind::operator_action, "resume ignored in state " + std::string(to_string(e.machine_.state())));
      }
    }
  }

  bool requests_pending() const {
    return e.abort_.load() || e.interrupt_.load() || e.pause_.load() || e.resume_.load();
  }

  // ---- one sample -------------------------------------------------------------
  void take_sample(const Tick& tick) {
    RunSample s;
    s.seq = tick.index;
    s.time_s = tick.deadline_s - e.options_.epoch_s;
    s.lateness_s = tick.lateness_s;
    if (tick.skipped > 0)
      event(db::EventKind::warning, std::to_string(tick.skipped) + " sampling deadline(s) missed before sample " +
                                         std::to_string(tick.index));
    heal_links(s.time_s);
    const LinksUp up{links->up(Instrument::scanner), links->up(Instrument::positioner)};
    const thermal::Status scanned = sampler->take(s, up);
    watch_links(s, up);
    if (up.scanner && up.positioner) {  // a lost link says so itself (watch_links)
      if (!scanned && !scan_failing) {
        event(db::EventKind::fault, "sample " + std::to_string(tick.index) + ": " + s.errors.front());
        message("instrument fault: " + s.errors.front());
      } else if (scanned && scan_failing) {
        event(db::EventKind::info, "instruments answering again at sample " + std::to_string(tick.index));
      }
      scan_failing = !scanned;
    }
    update_dut(s, s.time_s);

    // The chamber's values of this sample: only what was read in it (while the
    // link is down they stay empty, never the last good ones), and the
    // setpoint as the controller holds it (read back), not as requested.
    const S st = e.machine_.state();
    chamber_fresh = false;
    if (st == S::paused) {
      if (auto r = e.io_.chamber->read()) {
        chamber = r.value();
        chamber_fresh = true;
      }
    } else {
      runner->step();
      const auto& rs = runner->state();
      if (rs.reading_fresh) {
        thermal::ChamberReading cr = chamber.value_or(thermal::ChamberReading{});
        cr.air_temp_c = rs.air_temp_c;
        cr.setpoint_c = rs.held_setpoint_c;
        chamber = cr;
        chamber_fresh = true;
      }
    }
    s.state = std::string(to_string(e.machine_.state()));
    if (chamber && chamber_fresh) {
      s.air_temp_c = chamber->air_temp_c;
      if (std::isfinite(chamber->setpoint_c)) s.setpoint_c = chamber->setpoint_c;
    }
    if (chamber && !s.fixture_temp_c && chamber->has_product_temp && chamber_fresh)
      s.fixture_temp_c = chamber->product_temp_c;
    const int seg = runner->state().segment_index;
    if (seg >= 0) {
      const auto& planned = full.segments.at(static_cast<std::size_t>(origin.at(static_cast<std::size_t>(seg))));
      s.cycle = planned.cycle;
      s.segment = planned.index_in_cycle + 1;
    }
    e.recorder_.record_sample(s);
    const bool training_stop = training && training_after_sample(s);
    for (const auto& r : s.readings) {
      DeviceReading dr;
      dr.a_i_g = r.a_i_g;
      dr.valid = r.output_ma.has_value() && r.temp_c.has_value();
      dr.output_ma = r.output_ma.value_or(NAN);
      dr.temp_c = r.temp_c.value_or(NAN);
      devices[static_cast<std::size_t>(r.device_index)].readings.push_back(dr);
    }
    ++samples;
    last_k = tick.index;
    have_k = true;
    if (st != S::paused && !training_stop) follow_runner();
    publish_progress();
    if (e.options_.after_sample) e.options_.after_sample(s.time_s, tick.index);
  }

  // ---- instrument links and channels (link_supervisor.hpp, channel_watch.hpp) --
  void heal_links(double t_s) {
    for (const LinkChange& c : links->heal(t_s)) {
      event(db::EventKind::info, c.message,
            nlohmann::json{{"instrument", instrument_name(c.which)}, {"down_for_s", c.down_for_s},
                           {"attempts", c.attempts}, {"restored_at_s", c.time_s}}.dump());
      message(c.message);
      if (e.options_.on_link_restored) e.options_.on_link_restored(c);
    }
  }

  void watch_links(const RunSample& s, LinksUp asked) {
    for (auto [which, outcome] : {std::pair{Instrument::scanner, &s.scanner_status},
                                  std::pair{Instrument::positioner, &s.positioner_status}}) {
      if (auto c = links->report(which, *outcome, s.time_s)) {
        event(db::EventKind::fault, c->message,
              nlohmann::json{{"instrument", instrument_name(which)}, {"lost_at_s", c->time_s}}.dump());
        message(c->message);
      }
    }
    const bool scanned = asked.scanner && asked.positioner && s.scanner_status.has_value();
    for (const ChannelNotice& n : channels->update(s.seq, s.channel_faults, scanned)) {
      event(n.faulted ? db::EventKind::fault : db::EventKind::info, n.message, n.detail_json);
      message(n.message);
    }
  }

  // ---- thermal training (training_session.hpp) --------------------------------
  // Hook at every sample: a sample of a later cycle completes the one held.
  bool training_after_sample(const RunSample& s) {
    bool stop = false;
    if (auto done = training->completed_by(s)) stop = end_training_cycle(*done, false);
    training->add(s);
    return stop;
  }

  // Evaluate `cycle`, record every decision as a 'training' event, and end the
  // run early (chamber to its safe state, then finishing) when the rule says stop.
  bool end_training_cycle(int cycle, bool profile_done) {
    const TrainingConfig& cfg = *e.plan_.training;
    const CycleOutcome o = training->end_cycle(cycle, profile_done || cycle >= full.repeat_count);
    for (const auto& d : o.devices) {
      const std::string line = format_training_line(d, cfg);
      event(db::EventKind::training, line, training_decision_json(d, cfg));
      message("training: " + line);
    }
    const std::string what = "training after cycle " + std::to_string(cycle) + ": " +
                             (o.stop ? "stop: " : o.final_cycle ? "final: " : "continue: ") + o.reason;
    event(db::EventKind::training, what, cycle_outcome_json(o, cfg));
    message(what);
    if (o.stop && !profile_done && cycle < full.repeat_count && e.machine_.state() == S::running) {
      leave_chamber(ExitCause::abort);
      go(S::finishing, "thermal training: " + o.reason + "; profile ended after cycle " + std::to_string(cycle) +
                           " of " + std::to_string(full.repeat_count));
      return true;
    }
    return false;
  }

  std::vector<DeviceVerdict> verdicts() {
    const VerdictOptions vo = verdict_options_from_plan(e.plan_);
    std::vector<DeviceVerdict> out;
    // The grid the devices were asked for: every sample index up to the last,
    // less those interruptions left out (the station was not running then).
    const std::uint64_t grid_end = have_k ? last_k + 1 : (e.options_.resume ? e.options_.resume->next_sample : 0);
    const std::uint64_t gap = e.options_.resume ? e.options_.resume->gap_samples : 0;
    const std::uint64_t grid = grid_end > gap ? grid_end - gap : 0;
    for (std::size_t i = 0; i < devices.size(); ++i) {
      devices[i].expected_readings = grid * e.plan_.devices[i].positions_deg.size();
      out.push_back(evaluate_device(devices[i], vo));
      if (runner) {  // a verdict never passes over a period with the controller's loop off or in alarm
        out.back().checks.push_back(chamber_control_check(runner->state()));
        out.back().overall = overall_of(out.back().checks);
      }
      if (training) {
        out.back().checks.push_back(training->verdict_check(i));
        out.back().overall = overall_of(out.back().checks);
      }
    }
    return out;
  }
};

RunEngine::RunEngine(const Plan& plan, EngineInstruments instruments, thermal::Clock& clock, RunRecorder& recorder,
                     EngineOptions options)
    : plan_(plan), io_(instruments), clock_(clock), recorder_(recorder), options_(std::move(options)) {
  if (!io_.chamber || !io_.scanner) throw std::invalid_argument("RunEngine: chamber and scanner are required");
  if (plan_.positioner.has_value() != (io_.positioner != nullptr))
    throw std::invalid_argument("RunEngine: a positioner is required exactly when the plan has one");
}

RunSummary RunEngine::run() {
  if (ran_) throw std::logic_error("RunEngine::run called twice");
  ran_ = true;
  Impl m(*this);
  std::vector<DeviceVerdict> verdicts;
  m.slice_s = options_.wait_slice_s > 0.0 ? options_.wait_slice_s : std::min(plan_.interval_s, kRealTimeSlice_s);

  if (m.prepare() && m.connect() && m.start_profile()) {
    while (!is_terminal(machine_.state())) {
      m.handle_requests();
      if (is_terminal(machine_.state())) break;
      if (machine_.state() == S::finishing) {
        if (m.training && m.training->pending_cycle() > 0) (void)m.end_training_cycle(m.training->pending_cycle(), true);
        m.leave_chamber(ExitCause::end);
        if (auto st = recorder_.flush(); !st) m.event(db::EventKind::fault, "store flush: " + st.error().message);
        verdicts = m.verdicts();
        for (const auto& v : verdicts)
          m.event(v.overall == OverallVerdict::pass ? db::EventKind::info : db::EventKind::warning,
                  "verdict " + format_verdict_line(v), to_json(v).dump());
        m.go(S::completed, "verdict computed for " + std::to_string(plan_.devices.size()) + " device(s)");
        break;
      }
      auto tick = m.scheduler->wait_next([&] { return m.requests_pending(); }, m.slice_s);
      if (tick) m.take_sample(*tick);
    }
  }

  RunSummary sum;
  sum.final_state = machine_.state();
  sum.reason = machine_.history().empty() ? "" : machine_.history().back().reason;
  sum.samples = m.samples_before + m.samples;
  sum.session_samples = m.samples;
  sum.missed_deadlines = m.scheduler ? m.scheduler->missed_count() : 0;
  sum.suspensions = m.suspensions;
  sum.run_time_s = m.now_s();
  sum.verdicts = std::move(verdicts);
  if (auto st = recorder_.record_status(sum.final_state, sum.reason); !st) m.message("store: " + st.error().message);
  if (auto st = recorder_.flush(); !st) m.message("store flush: " + st.error().message);
  return sum;
}

}  // namespace ats::station
