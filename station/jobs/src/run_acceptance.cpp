// run_acceptance.cpp — the run's fit judged against [acceptance] (run_acceptance.hpp).
#include "ats/station/jobs/run_acceptance.hpp"

#include "ats/db/repository.hpp"
#include "ats/station/plan/plan.hpp"

#include <nlohmann/json.hpp>

namespace ats::station {

RunAcceptance accept_run(db::Database& db, db::RowId run_id, double time_s) {
  RunAcceptance out;
  auto run = db::find_run(db, run_id);
  if (!run) {
    out.failure = run.error().code == db::ErrorCode::not_found ? FitJobFailure::bad_input : FitJobFailure::runtime;
    out.message = run.error().message;
    return out;
  }
  const auto plan = load_plan_text(run.value().plan_toml, "run " + std::to_string(run_id) + " plan snapshot");
  if (!plan.ok() || !plan.plan->acceptance) return out;
  FitJobRequest req;
  req.run_id = run_id;
  const FitJobResult fits = run_fit_job(db, req);
  if (fits.failure != FitJobFailure::none) {
    out.failure = fits.failure;
    out.message = fits.message;
    return out;
  }
  for (const DeviceFit& d : fits.devices) {
    DeviceAcceptance a;
    a.device_id = d.device_id;
    a.verdict.serial = d.serial;
    a.fit_id = d.fit_id;
    a.reused = d.reused;
    a.verdict.checks = d.ok ? d.acceptance
                            : std::vector<VerdictCheck>{{"fit", CheckStatus::not_evaluated, 0.0, 0.0, "",
                                                         "the run's fit failed: " + d.error}};
    a.verdict.overall = overall_of(a.verdict.checks);
    nlohmann::json detail = to_json(a.verdict);
    detail["fit_id"] = a.fit_id ? nlohmann::json(*a.fit_id) : nlohmann::json(nullptr);
    db::NewEvent e;
    e.run_id = run_id;
    e.time_s = time_s;
    e.kind = a.verdict.overall == OverallVerdict::pass ? db::EventKind::info : db::EventKind::warning;
    e.message = "acceptance " + format_verdict_line(a.verdict);
    e.detail_json = detail.dump();
    if (auto id = db::add_event(db, e); !id) {
      out.failure = FitJobFailure::runtime;
      out.message = "recording the acceptance of " + d.serial + ": " + id.error().message;
      return out;
    }
    out.devices.push_back(std::move(a));
  }
  return out;
}

}  // namespace ats::station
