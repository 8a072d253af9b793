// cmd_trend_analysis.cpp — chart and comparison documents (see cmd_trend_analysis.hpp).
#include "cmd_trend_analysis.hpp"

#include "ats/fit/spc.hpp"

#include <cmath>
#include <cstdio>
#include <map>

namespace ats::app::trend {
namespace spc = ats::fit::spc;
namespace {

nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

std::string fmt_p(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, p < 1e-4 ? "%.1e" : "%.4f", p);
  return buf;
}

}  // namespace

std::optional<nlohmann::json> chart_document(const std::vector<db::TrendPoint>& points,
                                             const ChartOptions& o, std::string& error) {
  const std::size_t n = points.size();
  if (n < 2) {
    error = "a control chart needs at least 2 runs, the selection has " + std::to_string(n);
    return std::nullopt;
  }
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = points[i].value;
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
  const auto rep = spc::repeatability(x, o.last_n);

  nlohmann::json doc;
  doc["unit"] = points.front().unit;
  doc["runs"] = n;
  doc["devices"] = [&] {
    std::map<db::RowId, int> d;
    for (const auto& p : points) ++d[p.device_id];
    return d.size();
  }();
  nlohmann::json rows = nlohmann::json::array();
  std::size_t flagged_runs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = points[i];
    nlohmann::json r = {{"index", i + 1},           {"run_id", p.run_id},
                        {"guid", p.guid},           {"serial", p.serial},
                        {"lot", p.lot},             {"station", p.station},
                        {"started_at", p.started_at_utc}, {"device_run_index", p.device_run_index},
                        {"value", p.value},         {"sigma", opt(p.sigma)},
                        {"moving_range", opt(mr[i])}, {"flags", per[i]},
                        {"in_baseline", i + 1 >= first && i + 1 <= last}};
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
  doc["summary"] = {{"n", rep.n},         {"mean", rep.mean},
                    {"stddev", rep.stddev}, {"last_n", rep.last_n},
                    {"stddev_last", rep.stddev_last}};
  doc["spec"] = nullptr;
  doc["capability"] = nullptr;
  if (o.spec) {
    if (o.spec->unit != points.front().unit) {
      error = o.spec_source + ": spec unit '" + o.spec->unit + "' differs from the stored unit '" +
              points.front().unit + "'";
      return std::nullopt;
    }
    doc["spec"] = {{"lower", opt(o.spec->lower)}, {"upper", opt(o.spec->upper)},
                   {"unit", o.spec->unit}, {"file", o.spec_source}};
    auto cap = spc::capability(rep.mean, l.sigma_within, rep.stddev, {o.spec->lower, o.spec->upper});
    if (cap) {
      doc["capability"] = {{"cp", opt(cap.value().cp)}, {"cpk", opt(cap.value().cpk)},
                           {"pp", opt(cap.value().pp)}, {"ppk", opt(cap.value().ppk)}};
    } else {
      doc["capability_note"] = cap.error().message;
    }
  }
  return doc;
}

std::optional<nlohmann::json> compare_document(const std::vector<db::TrendPoint>& points,
                                               const std::string& by, double alpha,
                                               std::string& error) {
  // group -> device -> values
  std::map<std::string, std::map<db::RowId, std::vector<double>>> groups;
  for (const auto& p : points) {
    const std::string& g = by == "lot" ? p.lot : p.station;
    groups[g.empty() ? "(none)" : g][p.device_id].push_back(p.value);
  }
  nlohmann::json doc;
  doc["by"] = by;
  doc["unit"] = points.empty() ? "" : points.front().unit;
  nlohmann::json rows = nlohmann::json::array();
  std::vector<std::vector<double>> tested;
  std::vector<std::string> names;
  for (const auto& [name, devices] : groups) {
    std::vector<double> means;
    std::size_t values = 0;
    double ss_within = 0.0;
    for (const auto& [id, v] : devices) {
      const auto r = spc::repeatability(v, v.size());
      means.push_back(r.mean);
      values += v.size();
      ss_within += r.stddev * r.stddev * static_cast<double>(v.size() - 1);
    }
    const auto dm = spc::repeatability(means, means.size());
    nlohmann::json row = {{"group", name},
                          {"devices", devices.size()},
                          {"values", values},
                          {"device_mean", dm.mean},
                          {"device_mean_stddev", means.size() > 1 ? nlohmann::json(dm.stddev) : nlohmann::json()},
                          {"repeatability_pooled",
                           values > devices.size()
                               ? nlohmann::json(std::sqrt(ss_within / static_cast<double>(values - devices.size())))
                               : nlohmann::json()},
                          {"in_test", means.size() >= 2}};
    if (means.size() >= 2) {
      tested.push_back(means);
      names.push_back(name);
    }
    rows.push_back(std::move(row));
  }
  doc["groups"] = std::move(rows);
  if (tested.size() < 2) {
    error = "comparison by " + by + " needs at least 2 " + by + "s with 2 or more devices each, found " +
            std::to_string(tested.size());
    return std::nullopt;
  }
  auto main_test = tested.size() == 2 ? spc::welch_t_test(tested[0], tested[1]) : spc::welch_anova(tested);
  if (!main_test) {
    error = main_test.error().message;
    return std::nullopt;
  }
  const auto& t = main_test.value();
  doc["test"] = {{"method", t.method}, {"statistic", t.statistic}, {"df1", t.df1},
                 {"df2", t.df2},       {"p_value", t.p_value},     {"alpha", alpha}};
  if (tested.size() > 2) {
    if (auto a = spc::one_way_anova(tested)) {
      doc["anova"] = {{"method", "anova"}, {"statistic", a.value().statistic}, {"df1", a.value().df1},
                      {"df2", a.value().df2}, {"p_value", a.value().p_value}};
    }
  }
  doc["differ"] = t.p_value < alpha;
  doc["verdict"] = t.p_value < alpha ? by + "s differ: p = " + fmt_p(t.p_value)
                                     : "no evidence of a difference: p = " + fmt_p(t.p_value);
  return doc;
}

}  // namespace ats::app::trend
