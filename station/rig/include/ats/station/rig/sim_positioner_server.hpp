// sim_positioner_server.hpp — a simulated rotary table served on a pseudo-terminal.
//
// Serves the positioner command set (positioner.hpp, docs/instruments.md) in
// its own thread. Motion happens in simulated time read from the clock: a move
// from angle θ0 at time t0 to θ1 runs at rate_deg_per_s,
//     θ(t) = θ0 + sign(θ1 − θ0) · min(|θ1 − θ0|, rate · (t − t0)),
// and POS:SETT? answers 1 once settle_s has passed after arrival. Angles are
// absolute (no wrap-around: a table with cables turns back the way it came).
// Nothing sleeps, so stepped clocks work.
#pragma once

#include "ats/station/rig/pty_line_server.hpp"
#include "ats/station/instruments/scpi.hpp"
#include "ats/thermal/clock.hpp"
#include "ats/thermal/error.hpp"

#include <deque>
#include <mutex>
#include <string>

namespace ats::station {

enum class PositionerFault {
  no_reply,       ///< the next query gets no reply
  garbage_reply,  ///< the next query gets noise
  stall,          ///< the next move stops halfway and never settles
};

struct SimPositionerOptions {
  std::string link_path;                             ///< symlink, e.g. /tmp/ats-rig/positioner ("" = none)
  std::string identity = "ATS,SIM-POSITIONER,0,1.0";
  double rate_deg_per_s = 30;   ///< slew rate, sim seconds
  double settle_s = 2;          ///< settling after arrival, sim seconds
  double min_angle_deg = -360;  ///< travel; POS:MOVE beyond it queues -222
  double max_angle_deg = 360;
  double start_angle_deg = 0;
};

class SimPositionerServer {
 public:
  SimPositionerServer(const thermal::Clock& clock, SimPositionerOptions options = {});
  ~SimPositionerServer() { stop(); }
  SimPositionerServer(const SimPositionerServer&) = delete;             // owns a pty and a thread
  SimPositionerServer& operator=(const SimPositionerServer&) = delete;  // owns a pty and a thread

  [[nodiscard]] thermal::Status start();
  void stop();
  const std::string& client_path() const { return server_.client_path(); }

  /// Fault for the next query (no_reply, garbage_reply) or the next move (stall).
  void inject_fault(PositionerFault fault);

  /// True angle now (what POS:ANGL? would answer), deg — for the rig's physics.
  double angle_deg_now() const;
  bool settled_now() const;

 private:
  void handle(const std::string& line);
  double angle_at(double t_s) const;  // caller holds mutex_
  bool settled_at(double t_s) const;  // caller holds mutex_
  void reply_query(const std::string& text);

  const thermal::Clock& clock_;
  SimPositionerOptions options_;
  PtyLineServer server_;

  mutable std::mutex mutex_;
  double from_deg_;
  double to_deg_;
  double move_start_s_ = 0;
  bool stalled_ = false;
  bool stall_next_move_ = false;
  std::deque<PositionerFault> query_faults_;
  std::deque<scpi::QueueError> errors_;
};

}  // namespace ats::station
