// cmd_trend_compare.cpp — the lot / station comparison document (see cmd_trend_analysis.hpp).
//
// Lots hold different devices: the observation is a device's mean over its runs, groups are
// independent (Welch t / Welch ANOVA on the device means). Stations measure the same
// devices: a station offset is a difference WITHIN each device, so the devices are blocks
// (block ANOVA on the device × station table of means; paired t for two stations) and the
// device-to-device spread — often a thousand times the offset — leaves the error term.
//
// Detectable offset (80 % power, two-sided α):  δ = (t_{1−α/2,ν} + t_{0.8,ν}) · se with
//   blocks:       se = √(2·MSE / b),                       ν = (b − 1)(t − 1)
//   2 groups:     se = √(s_a²/n_a + s_b²/n_b),              ν = Welch–Satterthwaite
//   k > 2 groups: se = √(2·MS_within / n_h), n_h the harmonic mean of the group sizes, ν = N − k.
#include "cmd_trend_analysis.hpp"

#include "ats/fit/spc.hpp"
#include "ats/input/number_text.hpp"
#include "ats/reports/display_units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace ats::app::trend {
namespace spc = ats::fit::spc;
namespace {

std::string fmt_p(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, p < 1e-4 ? "%.1e" : "%.4f", p);
  return buf;
}

std::string fmt_g(double v, const char* f = "%.4g") { return input::number_text(f, v); }

nlohmann::json test_json(const spc::GroupTest& t) {
  return {{"method", t.method}, {"statistic", t.statistic}, {"df1", t.df1}, {"df2", t.df2}, {"p_value", t.p_value}};
}

using Groups = std::map<std::string, std::map<db::RowId, std::vector<double>>>;  // group → device → values

/// The groups table and the device means of the groups that can enter a test (≥ 2 devices).
nlohmann::json group_rows(const Groups& groups, std::vector<std::vector<double>>& tested) {
  nlohmann::json rows = nlohmann::json::array();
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
    rows.push_back({{"group", name},
                    {"devices", devices.size()},
                    {"values", values},
                    {"device_mean", dm.mean},
                    {"device_mean_stddev", means.size() > 1 ? nlohmann::json(dm.stddev) : nlohmann::json()},
                    {"repeatability_pooled",
                     values > devices.size()
                         ? nlohmann::json(std::sqrt(ss_within / static_cast<double>(values - devices.size())))
                         : nlohmann::json()},
                    {"in_test", means.size() >= 2}});
    if (means.size() >= 2) tested.push_back(means);
  }
  return rows;
}

/// Independent groups: Welch t or Welch ANOVA (+ classic ANOVA) and the detectable offset.
std::optional<nlohmann::json> independent_test(const std::vector<std::vector<double>>& tested, double alpha,
                                               std::string& error, double& detectable) {
  auto main_test = tested.size() == 2 ? spc::welch_t_test(tested[0], tested[1]) : spc::welch_anova(tested);
  if (!main_test) {
    error = main_test.error().message;
    return std::nullopt;
  }
  nlohmann::json out = {{"test", test_json(main_test.value())}};
  std::size_t n_total = 0;
  double ss_within = 0.0, inv_sum = 0.0;
  for (const auto& g : tested) {
    const auto r = spc::repeatability(g, g.size());
    n_total += g.size();
    ss_within += r.stddev * r.stddev * static_cast<double>(g.size() - 1);
    inv_sum += 1.0 / static_cast<double>(g.size());
  }
  if (tested.size() == 2) {
    const auto a = spc::repeatability(tested[0], tested[0].size()), b = spc::repeatability(tested[1], tested[1].size());
    const double se = std::sqrt(a.stddev * a.stddev / static_cast<double>(a.n) + b.stddev * b.stddev / static_cast<double>(b.n));
    detectable = spc::detectable_offset(se, main_test.value().df1, alpha, kDetectionPower);
  } else {
    const double k = static_cast<double>(tested.size());
    const double ms_within = ss_within / (static_cast<double>(n_total) - k);
    const double n_h = k / inv_sum;
    detectable = spc::detectable_offset(std::sqrt(2.0 * ms_within / n_h), static_cast<double>(n_total) - k, alpha,
                                        kDetectionPower);
    if (auto a = spc::one_way_anova(tested)) out["anova"] = test_json(a.value());
  }
  return out;
}

}  // namespace

std::optional<nlohmann::json> compare_document(const std::vector<db::TrendPoint>& points, const std::string& by,
                                               double alpha, std::string& error) {
  Groups groups;
  for (const auto& p : points) {
    const std::string& g = by == "lot" ? p.lot : p.station;
    groups[g.empty() ? "(none)" : g][p.device_id].push_back(p.value);
  }
  nlohmann::json doc;
  doc["by"] = by;
  doc["unit"] = points.empty() ? "" : points.front().unit;
  std::vector<std::vector<double>> tested;
  doc["groups"] = group_rows(groups, tested);
  if (tested.size() < 2) {
    error = "comparison by " + by + " needs at least 2 " + by + "s with 2 or more devices each, found " +
            std::to_string(tested.size());
    return std::nullopt;
  }
  double detectable = NAN;
  auto independent = independent_test(tested, alpha, error, detectable);
  if (!independent) return std::nullopt;
  const reports::ParameterDisplay pd = reports::parameter_display("", doc["unit"].get<std::string>());
  double reference = 0.0;  // relative (scale-factor) parameters: ppm of the overall mean
  for (const auto& p : points) reference += p.value / static_cast<double>(points.size());
  auto shown = [&](double spread) {
    return reports::format_plain(reports::spread_to_display(pd, spread, reference), 3) + " " + pd.unit;
  };

  std::string design = "independent";
  std::string how;
  spc::GroupTest main = {};
  if (by == "station") {
    // Devices measured on every station of the comparison are the blocks.
    std::vector<std::string> stations;
    for (const auto& [name, devices] : groups) stations.push_back(name);
    std::map<db::RowId, std::vector<double>> cells;  // device → mean per station (NaN = not measured)
    for (std::size_t j = 0; j < stations.size(); ++j)
      for (const auto& [id, v] : groups.at(stations[j])) {
        auto& row = cells.try_emplace(id, std::vector<double>(stations.size(), NAN)).first->second;
        row[j] = spc::repeatability(v, v.size()).mean;
      }
    std::vector<std::vector<double>> table;
    for (const auto& [id, row] : cells)
      if (std::all_of(row.begin(), row.end(), [](double v) { return std::isfinite(v); })) table.push_back(row);
    doc["blocks"] = {{"devices", table.size()}, {"excluded_devices", cells.size() - table.size()}};
    if (auto b = spc::block_anova(table)) {
      design = "blocked";
      main = b.value().test;
      detectable = spc::detectable_offset(std::sqrt(2.0 * b.value().mse / static_cast<double>(b.value().blocks)),
                                          main.df2, alpha, kDetectionPower);
      doc["test"] = test_json(main);
      doc["unblocked"] = (*independent)["test"];
      doc["blocks"]["residual_stddev"] = std::sqrt(b.value().mse);
      nlohmann::json means = nlohmann::json::object();
      for (std::size_t j = 0; j < stations.size(); ++j) means[stations[j]] = b.value().treatment_means[j];
      doc["blocks"]["station_means"] = means;
      how = "block ANOVA, devices as blocks: F = " + fmt_g(main.statistic) + ", df = " + fmt_g(main.df1, "%g") + ", " +
            fmt_g(main.df2, "%g") + "; " + std::to_string(table.size()) + " device(s) on every station";
    } else {
      doc["blocks"]["note"] = "no blocked test: " + b.error().message + "; devices compared as independent groups";
    }
  }
  if (design == "independent") {
    doc["test"] = (*independent)["test"];
    if (independent->contains("anova")) doc["anova"] = (*independent)["anova"];
    main.method = doc["test"]["method"].get<std::string>();
    main.statistic = doc["test"]["statistic"].get<double>();
    main.df1 = doc["test"]["df1"].get<double>();
    main.df2 = doc["test"]["df2"].get<double>();
    main.p_value = doc["test"]["p_value"].get<double>();
    how = main.method == "welch_t" ? "Welch t-test t = " + fmt_g(main.statistic) + ", df = " + fmt_g(main.df1)
                                   : "Welch ANOVA F = " + fmt_g(main.statistic) + ", df = " + fmt_g(main.df1, "%g") +
                                         ", " + fmt_g(main.df2);
  }
  doc["design"] = design;
  doc["test"]["alpha"] = alpha;
  doc["detectable_offset"] = std::isfinite(detectable) ? nlohmann::json(detectable) : nlohmann::json();
  doc["power"] = kDetectionPower;
  const bool differ = main.p_value < alpha;
  doc["differ"] = differ;
  doc["verdict"] = (differ ? by + "s differ: p = " : "no evidence of a difference: p = ") + fmt_p(main.p_value) + " (" +
                   how + "); smallest " + by + " offset this comparison finds with 80 % power at \u03b1 = " +
                   fmt_g(alpha, "%g") + ": " + (std::isfinite(detectable) ? shown(detectable) : std::string("—"));
  return doc;
}

}  // namespace ats::app::trend
