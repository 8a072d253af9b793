// cmd_trend_text.cpp — text and CSV renderings of the trend documents (see cmd_trend_text.hpp).
#include "cmd_trend_text.hpp"

#include "json_output.hpp"

#include "ats/reports/html_trend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace ats::app::trend {
namespace {

using nlohmann::json;

std::string csv_field(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_float()) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.17g", v.get<double>());
    return buf;
  }
  return ats::app::json_text(v, -1);
}

std::string rules(const json& f, const char* sep) {
  std::string s;
  for (const auto& r : f) s += (s.empty() ? "" : sep) + std::to_string(r.get<int>());
  return s;
}

double num(const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); }


}  // namespace

void print_chart_text(const json& d) {
  const reports::SeriesDisplay sd = reports::trend_display(d);
  const auto pd = reports::parameter_display(d.value("parameter", std::string()), d["unit"].get<std::string>());
  const json& l = d["limits"];
  const double sigma = sd.spread(num(l["sigma_within"]));
  auto v = [&](const json& x) { return x.is_number() ? reports::format_like_sigma(sd.value(x.get<double>()), sigma) : std::string("-"); };
  auto s = [&](const json& x) { return x.is_number() ? reports::format_like_sigma(sd.spread(x.get<double>()), sigma) : std::string("-"); };
  const bool centred = d.value("centred", false);
  const bool many = d["devices"].get<int>() > 1;
  std::printf("%s %s, %s (%s) in %s: %d runs of %d device(s), baseline runs %d-%d of the selection\n",
              d["scope"].get<std::string>().c_str(), d["key"].get<std::string>().c_str(), pd.title.c_str(),
              d["parameter"].get<std::string>().c_str(), sd.note.empty() ? sd.unit.c_str() : sd.note.c_str(),
              d["runs"].get<int>(), d["devices"].get<int>(),
              d["baseline"]["first_run"].get<int>(), d["baseline"]["last_run"].get<int>());
  if (centred)
    std::printf("values centred on each device's own mean (value - device mean): the chart shows run-to-run "
                "variation, not the spread between devices\n");
  std::printf("%5s %7s  %-24s %-9s %s%12s %10s %10s  %s\n", "#", "run", "started_at", "station",
              many ? "serial     " : "", centred ? "value-mean" : "value", "sigma", "MR", "flags");
  for (const auto& p : d["points"]) {
    std::string flags = p["flags"].empty() ? "" : "rule " + rules(p["flags"], ";");
    if (p.value("mr_flag", false)) flags += std::string(flags.empty() ? "" : ", ") + "MR > UCL";
    std::string serial = p["serial"].get<std::string>();
    serial.resize(std::max<std::size_t>(serial.size(), 10), ' ');
    std::printf("%5d %7lld  %-24s %-9s %s%12s %10s %10s  %s\n", p["index"].get<int>(), p["run_id"].get<long long>(),
                p["started_at"].get<std::string>().c_str(), p["station"].get<std::string>().c_str(),
                many ? (serial + " ").c_str() : "", v(p["charted_value"]).c_str(), s(p["sigma"]).c_str(),
                s(p["moving_range"]).c_str(), flags.c_str());
  }
  const json& sm = d["summary"];
  std::printf("I chart: centre %s, UCL %s, LCL %s %s (sigma_within %s); MR chart: MR-bar %s, UCL %s %s\n",
              v(l["centre"]).c_str(), v(l["ucl"]).c_str(), v(l["lcl"]).c_str(), sd.unit.c_str(),
              s(l["sigma_within"]).c_str(), s(l["mr_bar"]).c_str(), s(l["mr_ucl"]).c_str(), sd.unit.c_str());
  if (centred && sm.contains("pooled_repeatability"))
    std::printf("repeatability (pooled over devices): sigma %s %s over %d runs; last %d runs: sigma %s %s\n",
                s(sm["pooled_repeatability"]).c_str(), sd.unit.c_str(), sm["n"].get<int>(), sm["last_n"].get<int>(),
                s(sm["stddev_last"]).c_str(), sd.unit.c_str());
  else
    std::printf("repeatability: mean %s %s, sigma %s %s over %d runs, sigma %s %s over the last %d\n",
                v(sm["mean"]).c_str(), sd.unit.c_str(), s(sm["stddev"]).c_str(), sd.unit.c_str(), sm["n"].get<int>(),
                s(sm["stddev_last"]).c_str(), sd.unit.c_str(), sm["last_n"].get<int>());
  const std::string unit = d["unit"].get<std::string>();
  const double ref = reports::trend_values_mean(d);
  auto text = [&](const json& x, bool spread) {
    return x.is_number() ? reports::parameter_text(pd, unit, x.get<double>(), spread, ref) : std::string("-");
  };
  if (d.contains("device_means")) {
    std::printf("device means: %zu devices", d["device_means"].size());
    if (d["capability"].is_object())
      std::printf(", mean %s, sd %s", text(d["capability"]["mean"], false).c_str(), text(d["capability"]["stddev"], true).c_str());
    std::printf("\n");
  }
  if (d["spec"].is_object()) {
    const json& sp = d["spec"];
    std::printf("spec limits (%s): lower %s, upper %s\n", sp["file"].get<std::string>().c_str(),
                text(sp["lower"], false).c_str(), text(sp["upper"], false).c_str());
    if (d["capability"].is_object()) {
      const json& c = d["capability"];
      std::printf("capability of the %d device means: Pp %s, Ppk %s\n", c["n"].get<int>(),
                  c["pp"].is_number() ? reports::format_fixed(c["pp"].get<double>(), 2).c_str() : "-",
                  c["ppk"].is_number() ? reports::format_fixed(c["ppk"].get<double>(), 2).c_str() : "-");
    }
    if (d.contains("spec_margin")) {
      const json& m = d["spec_margin"];
      std::printf("this unit's mean %s lies %s above the lower and %s below the upper limit\n", text(m["mean"], false).c_str(),
                  text(m["to_lower"], true).c_str(), text(m["to_upper"], true).c_str());
    }
  }
  if (d.contains("capability_note")) std::printf("capability: %s\n", d["capability_note"].get<std::string>().c_str());
  else if (d.contains("spec_note")) std::printf("capability: %s\n", d["spec_note"].get<std::string>().c_str());
  std::printf("flagged runs: %d", d["flagged_runs"].get<int>());
  const char* sep = ": ";
  for (const auto& p : d["points"])
    if (!p["flags"].empty()) {
      std::printf("%srun %lld (#%d, rule %s)", sep, p["run_id"].get<long long>(), p["index"].get<int>(),
                  rules(p["flags"], ";").c_str());
      sep = ", ";
    }
  std::printf("\nmoving range above its UCL: %zu", d["mr_flags"].size());
  sep = ": ";
  for (const auto& p : d["points"])
    if (p.value("mr_flag", false)) {
      std::printf("%srun %lld (#%d)", sep, p["run_id"].get<long long>(), p["index"].get<int>());
      sep = ", ";
    }
  std::printf("\n");
}

void print_chart_csv(const json& d) {
  std::printf("index,run_id,guid,serial,lot,station,started_at,value,sigma,unit,charted_value,moving_range,flags,"
              "mr_flag,in_baseline\n");
  for (const auto& p : d["points"]) {
    std::printf("%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", csv_field(p["index"]).c_str(),
                csv_field(p["run_id"]).c_str(), csv_field(p["guid"]).c_str(), csv_field(p["serial"]).c_str(),
                csv_field(p["lot"]).c_str(), csv_field(p["station"]).c_str(), csv_field(p["started_at"]).c_str(),
                csv_field(p["value"]).c_str(), csv_field(p["sigma"]).c_str(), d["unit"].get<std::string>().c_str(),
                csv_field(p["charted_value"]).c_str(), csv_field(p["moving_range"]).c_str(),
                rules(p["flags"], ";").c_str(), csv_field(p["mr_flag"]).c_str(), csv_field(p["in_baseline"]).c_str());
  }
}

void print_compare_text(const json& d) {
  const std::string unit = d["unit"].get<std::string>();
  const auto pd = reports::parameter_display(d.value("parameter", std::string()), unit);
  std::printf("%s (%s) by %s in %s; observation = a device's mean over its runs in the group\n", pd.title.c_str(),
              d.value("parameter", std::string()).c_str(), d["by"].get<std::string>().c_str(),
              pd.relative ? unit.c_str() : pd.unit.c_str());
  std::printf("%-12s %8s %8s %16s %16s %16s\n", d["by"].get<std::string>().c_str(), "devices", "values", "device mean",
              "sd of devices", "repeatability");
  for (const auto& g : d["groups"]) {
    const double ref = num(g["device_mean"]);
    auto text = [&](const json& x, bool spread) {
      return x.is_number() ? reports::parameter_text(pd, unit, x.get<double>(), spread, ref) : std::string("-");
    };
    std::printf("%-12s %8d %8d %16s %16s %16s%s\n", g["group"].get<std::string>().c_str(), g["devices"].get<int>(),
                g["values"].get<int>(), text(g["device_mean"], false).c_str(), text(g["device_mean_stddev"], true).c_str(),
                text(g["repeatability_pooled"], true).c_str(), g["in_test"].get<bool>() ? "" : "  (not tested: < 2 devices)");
  }
  if (d.contains("blocks")) {
    const json& b = d["blocks"];
    if (b.contains("note")) std::printf("%s\n", b["note"].get<std::string>().c_str());
    else
      std::printf("paired by device: %d device(s) measured on every station (%d left out), residual sd %s\n",
                  b["devices"].get<int>(), b["excluded_devices"].get<int>(),
                  reports::parameter_text(pd, unit, b["residual_stddev"].get<double>(), true,
                                          num(d["groups"][0]["device_mean"])).c_str());
  }
  std::printf("%s\n", d["verdict"].get<std::string>().c_str());
  if (d.contains("unblocked")) {
    const json& u = d["unblocked"];
    std::printf("for contrast, ignoring the pairing (%s): p = %.4g\n",
                u["method"].get<std::string>() == "welch_t" ? "Welch t-test on device means" : "Welch ANOVA on device means",
                u["p_value"].get<double>());
  }
  if (d.contains("anova")) {
    std::printf("classic one-way ANOVA: F = %.4g, df = %g, %g, p = %.4g\n", d["anova"]["statistic"].get<double>(),
                d["anova"]["df1"].get<double>(), d["anova"]["df2"].get<double>(), d["anova"]["p_value"].get<double>());
  }
}

void print_compare_csv(const json& d) {
  const json& t = d["test"];
  std::printf("group,devices,values,device_mean,device_mean_stddev,repeatability_pooled,unit,in_test,design,test,"
              "statistic,df1,df2,p_value,detectable_offset\n");
  for (const auto& g : d["groups"]) {
    std::printf("%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", csv_field(g["group"]).c_str(),
                csv_field(g["devices"]).c_str(), csv_field(g["values"]).c_str(), csv_field(g["device_mean"]).c_str(),
                csv_field(g["device_mean_stddev"]).c_str(), csv_field(g["repeatability_pooled"]).c_str(),
                d["unit"].get<std::string>().c_str(), csv_field(g["in_test"]).c_str(), csv_field(d["design"]).c_str(),
                csv_field(t["method"]).c_str(), csv_field(t["statistic"]).c_str(), csv_field(t["df1"]).c_str(),
                csv_field(t["df2"]).c_str(), csv_field(t["p_value"]).c_str(), csv_field(d["detectable_offset"]).c_str());
  }
}

}  // namespace ats::app::trend
