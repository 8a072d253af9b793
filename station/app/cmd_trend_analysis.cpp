// cmd_trend_analysis.cpp — the chart document (see cmd_trend_analysis.hpp); the group
// comparison is in cmd_trend_compare.cpp.
#include "cmd_trend_analysis.hpp"

#include "ats/fit/spc.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace ats::app::trend {
namespace spc = ats::fit::spc;
namespace {

nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

struct DeviceMeans {
  nlohmann::json rows = nlohmann::json::array();  // device_means of the document
  std::vector<double> means;                      // in order of the devices' first run
  std::map<db::RowId, double> mean_of;
};

/// Each device's mean and spread over its runs of the selection, in order of first run.
DeviceMeans device_means(const std::vector<db::TrendPoint>& points) {
  std::map<db::RowId, std::vector<double>> values;
  std::vector<std::pair<db::RowId, std::size_t>> first;  // device, index of its first run
  std::map<db::RowId, std::string> serial;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!values.contains(points[i].device_id)) first.emplace_back(points[i].device_id, i);
    values[points[i].device_id].push_back(points[i].value);
    serial[points[i].device_id] = points[i].serial;
  }
  DeviceMeans out;
  for (const auto& [id, index] : first) {
    const auto r = spc::repeatability(values[id], values[id].size());
    out.means.push_back(r.mean);
    out.mean_of[id] = r.mean;
    out.rows.push_back({{"serial", serial[id]}, {"runs", r.n}, {"mean", r.mean},
                        {"stddev", r.n > 1 ? nlohmann::json(r.stddev) : nlohmann::json()},
                        {"first_index", index + 1}});
  }
  return out;
}

/// Where the spec applies and what it says about the selection.
void add_spec(nlohmann::json& doc, const ChartOptions& o, const spc::Repeatability& rep, const DeviceMeans* dm) {
  const ParameterLimits& spec = *o.spec;
  doc["spec"] = {{"lower", opt(spec.lower)}, {"upper", opt(spec.upper)}, {"unit", spec.unit}, {"file", o.spec_source}};
  if (!dm) {
    // One unit: the spec is a limit on its value; its run-to-run scatter is not a process
    // whose capability the spec describes. Say how far the unit's mean is from the limits.
    doc["spec_margin"] = {{"mean", rep.mean},
                          {"to_lower", spec.lower ? nlohmann::json(rep.mean - *spec.lower) : nlohmann::json()},
                          {"to_upper", spec.upper ? nlohmann::json(*spec.upper - rep.mean) : nlohmann::json()}};
    doc["capability_note"] =
        "Cp/Cpk not given for one unit: the spec limits apply to a unit's value, not to its run-to-run scatter";
    return;
  }
  // Lot / station: the spec applies to every unit, so judge the units: Pp/Ppk of the
  // device means (no rational subgroups: no Cp/Cpk).
  const auto means = spc::repeatability(dm->means, dm->means.size());
  auto cap = spc::capability(means.mean, means.stddev, means.stddev, {spec.lower, spec.upper});
  if (!cap) {
    doc["capability_note"] = "capability of the device means: " + cap.error().message;
    return;
  }
  doc["capability"] = {{"cp", nullptr},
                       {"cpk", nullptr},
                       {"pp", opt(cap.value().pp)},
                       {"ppk", opt(cap.value().ppk)},
                       {"applies_to", "device_means"},
                       {"n", means.n},
                       {"mean", means.mean},
                       {"stddev", means.stddev}};
  doc["capability_note"] = "Pp/Ppk of the " + std::to_string(means.n) +
                           " device means against the spec (the limits apply to each unit's value); "
                           "no Cp/Cpk: the runs of a lot or station are not rational subgroups";
}

}  // namespace

std::optional<nlohmann::json> chart_document(const std::vector<db::TrendPoint>& points,
                                             const ChartOptions& o, std::string& error) {
  const std::size_t n = points.size();
  if (n < 2) {
    error = "a control chart needs at least 2 runs, the selection has " + std::to_string(n);
    return std::nullopt;
  }
  std::vector<double> value(n);
  std::vector<long long> device(n);
  for (std::size_t i = 0; i < n; ++i) {
    value[i] = points[i].value;
    device[i] = points[i].device_id;
  }
  std::optional<DeviceMeans> dm;
  if (o.centre_by_device) dm = device_means(points);
  // x: what is charted — the values, or each value about its device's mean.
  const std::vector<double> x = o.centre_by_device ? spc::centre_by_group(value, device) : value;
  const std::size_t first = o.baseline_first.value_or(1);
  const std::size_t last = o.baseline_last.value_or(std::min(kDefaultBaselineRuns, n));
  if (first < 1 || last > n || first >= last) {
    error = "baseline runs " + std::to_string(first) + ":" + std::to_string(last) +
            " must satisfy 1 <= A < B <= " + std::to_string(n) + " (runs in the selection)";
    return std::nullopt;
  }
  auto limits = spc::imr_limits(x, first - 1, last);
  if (!limits) {
    error = limits.error().message;
    return std::nullopt;
  }
  const auto& l = limits.value();
  const auto mr = spc::moving_ranges(x);
  const auto flags = spc::nelson_rules(x, l.centre, l.sigma_within);
  const auto per = spc::flags_per_point(n, flags);
  const auto mr_flagged = spc::mr_flags(mr, l.mr_ucl);
  const auto rep = spc::repeatability(x, o.last_n);

  nlohmann::json doc;
  doc["unit"] = points.front().unit;
  doc["runs"] = n;
  doc["devices"] = [&] {
    std::map<db::RowId, int> d;
    for (const auto& p : points) ++d[p.device_id];
    return d.size();
  }();
  doc["centred"] = o.centre_by_device;
  nlohmann::json rows = nlohmann::json::array();
  std::size_t flagged_runs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = points[i];
    const bool mr_flag = std::find(mr_flagged.begin(), mr_flagged.end(), i) != mr_flagged.end();
    nlohmann::json r = {{"index", i + 1},
                        {"run_id", p.run_id},
                        {"guid", p.guid},
                        {"serial", p.serial},
                        {"lot", p.lot},
                        {"station", p.station},
                        {"started_at", p.started_at_utc},
                        {"device_run_index", p.device_run_index},
                        {"value", p.value},
                        {"sigma", opt(p.sigma)},
                        {"charted_value", x[i]},
                        {"moving_range", opt(mr[i])},
                        {"flags", per[i]},
                        {"mr_flag", mr_flag},
                        {"in_baseline", i + 1 >= first && i + 1 <= last}};
    if (dm) r["device_mean"] = dm->mean_of.at(p.device_id);
    flagged_runs += per[i].empty() ? 0 : 1;
    rows.push_back(std::move(r));
  }
  doc["points"] = std::move(rows);
  doc["baseline"] = {{"first_run", first}, {"last_run", last}};
  doc["limits"] = {{"centre", l.centre}, {"ucl", l.ucl},       {"lcl", l.lcl},
                   {"mr_bar", l.mr_bar}, {"mr_ucl", l.mr_ucl}, {"sigma_within", l.sigma_within}};
  nlohmann::json fl = nlohmann::json::array();
  for (const auto& f : flags) fl.push_back({{"index", f.index + 1}, {"rule", f.rule}});
  doc["flags"] = std::move(fl);
  doc["flagged_runs"] = flagged_runs;
  nlohmann::json mrf = nlohmann::json::array();
  for (std::size_t i : mr_flagged) mrf.push_back({{"index", i + 1}});
  doc["mr_flags"] = std::move(mrf);
  doc["summary"] = {{"n", rep.n},         {"mean", rep.mean},
                    {"stddev", rep.stddev}, {"last_n", rep.last_n},
                    {"stddev_last", rep.stddev_last}};
  if (dm) {
    doc["device_means"] = dm->rows;
    // Run-to-run repeatability pooled over the devices: √(Σ (x − x̄_device)² / (N − D)).
    double ss = 0.0;
    for (double v : x) ss += v * v;
    const std::size_t devices = dm->means.size();
    doc["summary"]["pooled_repeatability"] = n > devices ? nlohmann::json(std::sqrt(ss / static_cast<double>(n - devices)))
                                                         : nlohmann::json();
  }
  doc["spec"] = nullptr;
  doc["capability"] = nullptr;
  if (o.spec) {
    if (o.spec->unit != points.front().unit) {
      error = o.spec_source + ": spec unit '" + o.spec->unit + "' differs from the stored unit '" +
              points.front().unit + "'";
      return std::nullopt;
    }
    add_spec(doc, o, spc::repeatability(value, value.size()), dm ? &*dm : nullptr);
  }
  return doc;
}

}  // namespace ats::app::trend
