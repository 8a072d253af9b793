// cmd_trend_text.hpp — `ats trend` for people (text) and for spreadsheets (CSV), both from
// the documents of cmd_trend_analysis.hpp. Text is in display units (µg, ppm, …) with the
// digits σ allows and names runs by their run id; CSV keeps the stored unit (column `unit`).
#pragma once

#include "ats/reports/display_units.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace ats::app::trend {

void print_chart_text(const nlohmann::json& doc);
void print_chart_csv(const nlohmann::json& doc);
void print_compare_text(const nlohmann::json& doc);
void print_compare_csv(const nlohmann::json& doc);

}  // namespace ats::app::trend
