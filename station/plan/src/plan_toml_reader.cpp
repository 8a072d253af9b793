// plan_toml_reader.cpp — typed, error-collecting reads from a toml++ table.
#include "ats/station/plan/plan_toml_reader.hpp"

#include "ats/input/text.hpp"
#include "ats/input/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ats::station {

namespace {

std::string fmt_number(double v) { return input::number_text("%.10g", v); }

int line_of(const toml::source_region& r) { return static_cast<int>(r.begin.line); }
int column_of(const toml::source_region& r) { return static_cast<int>(r.begin.column); }

}  // namespace

// ---------------------------------------------------------------- sink

void PlanErrorSink::add(const toml::source_region& where, std::string key, std::string message) {
  errors_.push_back({file_, line_of(where), column_of(where), input::printable(key), input::printable(message)});
}

void PlanErrorSink::remember(const std::string& key, const toml::source_region& where) {
  positions_[key] = where.begin;
}

void PlanErrorSink::add_at(const std::string& key, std::string message, const std::string& fallback_key) {
  for (std::string probe : {key, fallback_key}) {
    while (!probe.empty()) {
      auto it = positions_.find(probe);
      if (it != positions_.end()) {
        errors_.push_back({file_, static_cast<int>(it->second.line), static_cast<int>(it->second.column),
                           input::printable(key), input::printable(message)});
        return;
      }
      // Strip the last ".name" or "[i]" and try the parent.
      const auto cut = probe.find_last_of(".[");
      probe.resize(cut == std::string::npos ? 0 : cut);
    }
  }
  errors_.push_back({file_, 1, 1, input::printable(key), input::printable(message)});
}

std::vector<PlanError> PlanErrorSink::take() {
  std::stable_sort(errors_.begin(), errors_.end(), [](const PlanError& a, const PlanError& b) {
    return a.line != b.line ? a.line < b.line : a.column < b.column;
  });
  std::vector<PlanError> out;
  for (auto& e : errors_) {
    const bool dup = std::any_of(out.begin(), out.end(), [&](const PlanError& o) {
      return o.line == e.line && o.key == e.key && o.message == e.message;
    });
    if (!dup) out.push_back(std::move(e));
  }
  errors_.clear();
  return out;
}

// ---------------------------------------------------------------- rules

std::string NumberRule::range_text() const {
  if (min && max) {
    return " in " + std::string(min_open ? "(" : "[") + fmt_number(*min) + ", " + fmt_number(*max) +
           (max_open ? ")" : "]");
  }
  if (min) return std::string(min_open ? " > " : " >= ") + fmt_number(*min);
  if (max) return std::string(max_open ? " < " : " <= ") + fmt_number(*max);
  return "";
}

bool NumberRule::admits(double v) const {
  if (!std::isfinite(v)) return false;
  if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

NumberRule positive(std::string what) { return {std::move(what), 0.0, true, std::nullopt, false, false}; }
NumberRule non_negative(std::string what) { return {std::move(what), 0.0, false, std::nullopt, false, false}; }
NumberRule in_range(std::string what, double min_v, double max_v) {
  return {std::move(what), min_v, false, max_v, false, false};
}
NumberRule int_in_range(std::string what, long long min_v, long long max_v) {
  return {std::move(what), static_cast<double>(min_v), false, static_cast<double>(max_v), false, true};
}

// ---------------------------------------------------------------- helpers

std::string describe_node(const toml::node& node) {
  if (auto v = node.as_string()) return "\"" + v->get() + "\"";
  if (auto v = node.as_integer()) return std::to_string(v->get());
  if (auto v = node.as_floating_point()) return fmt_number(v->get());
  if (auto v = node.as_boolean()) return v->get() ? "true" : "false";
  if (node.is_table()) return "a table";
  if (node.is_array()) return "an array";
  if (node.is_date() || node.is_time() || node.is_date_time()) return "a date/time";
  return "a value";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// ---------------------------------------------------------------- reader

TableReader::TableReader(const toml::table& table, std::string prefix, PlanErrorSink& sink)
    : table_(&table), prefix_(std::move(prefix)), sink_(&sink) {
  sink_->remember(prefix_, table_->source());
}

std::string TableReader::key_path(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

bool TableReader::has(std::string_view key) const { return table_->get(key) != nullptr; }

const toml::node* TableReader::find(std::string_view key) {
  known_.insert(std::string(key));
  const toml::node* n = table_->get(key);
  if (n) sink_->remember(key_path(key), n->source());
  return n;
}

void TableReader::type_error(std::string_view key, const toml::node& node, const std::string& expected) {
  sink_->add(node.source(), key_path(key), "expected " + expected + ", got " + describe_node(node));
}

void TableReader::error_here(const std::string& message) { sink_->add(table_->source(), prefix_, message); }

void TableReader::error_at(std::string_view key, const std::string& message) {
  const toml::node* n = table_->get(key);
  sink_->add(n ? n->source() : table_->source(), key_path(key), message);
}

void TableReader::missing(std::string_view key, const std::string& expected) {
  const std::string where = prefix_.empty() ? "the plan" : "[" + prefix_ + "]";
  sink_->add(table_->source(), key_path(key), "missing in " + where + "; expected " + expected);
}

void TableReader::reject(std::string_view key, const std::string& message) {
  known_.insert(std::string(key));
  rejected_.insert(std::string(key));
  if (const toml::node* n = table_->get(key)) sink_->add(n->source(), key_path(key), message);
}

std::optional<double> TableReader::number(std::string_view key, const NumberRule& rule) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  const std::string expected = rule.what + rule.range_text() + (rule.integer ? " (an integer)" : "");
  double v = 0.0;
  if (auto i = n->as_integer()) {
    v = static_cast<double>(i->get());
  } else if (auto f = n->as_floating_point(); f && !rule.integer) {
    v = f->get();
  } else {
    type_error(key, *n, expected);
    return std::nullopt;
  }
  if (!rule.admits(v)) {
    type_error(key, *n, expected);
    return std::nullopt;
  }
  return v;
}

double TableReader::number_or(std::string_view key, double fallback, const NumberRule& rule) {
  return number(key, rule).value_or(fallback);
}

std::optional<double> TableReader::required_number(std::string_view key, const NumberRule& rule) {
  if (!has(key)) {
    known_.insert(std::string(key));
    missing(key, rule.what + rule.range_text());
    return std::nullopt;
  }
  return number(key, rule);
}

std::optional<long long> TableReader::integer(std::string_view key, const NumberRule& rule) {
  NumberRule r = rule;
  r.integer = true;
  auto v = number(key, r);
  if (!v) return std::nullopt;
  return static_cast<long long>(*v);
}

int TableReader::integer_or(std::string_view key, int fallback, const NumberRule& rule) {
  auto v = integer(key, rule);
  return v ? static_cast<int>(*v) : fallback;
}

std::optional<int> TableReader::required_integer(std::string_view key, const NumberRule& rule) {
  if (!has(key)) {
    known_.insert(std::string(key));
    missing(key, rule.what + rule.range_text());
    return std::nullopt;
  }
  auto v = integer(key, rule);
  if (!v) return std::nullopt;
  return static_cast<int>(*v);
}

std::optional<bool> TableReader::boolean(std::string_view key) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  if (auto b = n->as_boolean()) return b->get();
  type_error(key, *n, "true or false");
  return std::nullopt;
}

bool TableReader::boolean_or(std::string_view key, bool fallback) { return boolean(key).value_or(fallback); }

std::optional<std::string> TableReader::string(std::string_view key, std::string_view what, bool allow_empty) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  auto s = n->as_string();
  const std::string expected = allow_empty ? std::string(what) : std::string(what) + " (non-empty)";
  if (!s) {
    type_error(key, *n, expected);
    return std::nullopt;
  }
  const std::string& text = s->get();
  const bool blank = text.find_first_not_of(" \t") == std::string::npos;
  if (blank && !allow_empty) {
    type_error(key, *n, expected);
    return std::nullopt;
  }
  if (const auto problem = input::one_line_problem(text)) {
    sink_->add(n->source(), key_path(key), "expected " + expected + " on one line without control characters, got " +
                                               describe_node(*n) + ": " + *problem);
    return std::nullopt;
  }
  return text;
}

std::optional<std::string> TableReader::required_string(std::string_view key, std::string_view what) {
  if (!has(key)) {
    known_.insert(std::string(key));
    missing(key, std::string(what));
    return std::nullopt;
  }
  return string(key, what);
}

std::optional<std::size_t> TableReader::choice(std::string_view key, const std::vector<std::string>& choices) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  std::string expected = "one of";
  for (std::size_t i = 0; i < choices.size(); ++i) expected += (i ? ", \"" : " \"") + choices[i] + "\"";
  auto s = n->as_string();
  if (s) {
    for (std::size_t i = 0; i < choices.size(); ++i)
      if (s->get() == choices[i]) return i;
  }
  type_error(key, *n, expected);
  return std::nullopt;
}

std::optional<std::vector<double>> TableReader::number_list(std::string_view key, const NumberRule& rule) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  const std::string expected = rule.what + rule.range_text() + (rule.integer ? " (an integer)" : "");
  auto arr = n->as_array();
  if (!arr) {
    type_error(key, *n, "an array of " + expected);
    return std::nullopt;
  }
  std::vector<double> out;
  bool ok = true;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    const std::string path = key_path(key) + "[" + std::to_string(i) + "]";
    double v = 0.0;
    if (auto iv = e.as_integer()) {
      v = static_cast<double>(iv->get());
    } else if (auto fv = e.as_floating_point(); fv && !rule.integer) {
      v = fv->get();
    } else {
      sink_->add(e.source(), path, "expected " + expected + ", got " + describe_node(e));
      ok = false;
      continue;
    }
    if (!rule.admits(v)) {
      sink_->add(e.source(), path, "expected " + expected + ", got " + describe_node(e));
      ok = false;
      continue;
    }
    sink_->remember(path, e.source());
    out.push_back(v);
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<std::vector<int>> TableReader::integer_list(std::string_view key, const NumberRule& rule) {
  NumberRule r = rule;
  r.integer = true;
  auto v = number_list(key, r);
  if (!v) return std::nullopt;
  return std::vector<int>(v->begin(), v->end());
}

const toml::table* TableReader::sub_table(std::string_view key, bool required) {
  const toml::node* n = find(key);
  if (!n) {
    if (required) missing(key, "a table [" + key_path(key) + "]");
    return nullptr;
  }
  if (auto t = n->as_table()) return t;
  type_error(key, *n, "a table [" + key_path(key) + "]");
  return nullptr;
}

std::vector<const toml::table*> TableReader::table_array(std::string_view key, bool required) {
  const toml::node* n = find(key);
  std::vector<const toml::table*> out;
  if (!n) {
    if (required) missing(key, "one or more [[" + key_path(key) + "]] tables");
    return out;
  }
  auto arr = n->as_array();
  if (!arr) {
    type_error(key, *n, "one or more [[" + key_path(key) + "]] tables");
    return out;
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    if (auto t = e.as_table()) {
      out.push_back(t);
    } else {
      sink_->add(e.source(), key_path(key) + "[" + std::to_string(i) + "]",
                 "expected a table, got " + describe_node(e));
      out.push_back(nullptr);
    }
  }
  return out;
}

void TableReader::finish() {
  std::string allowed;
  for (const auto& k : known_) {
    if (rejected_.count(k)) continue;
    allowed += (allowed.empty() ? "" : ", ") + k;
  }
  for (auto&& [k, node] : *table_) {
    const std::string name(k.str());
    if (known_.count(name)) continue;
    std::string best;
    std::size_t best_d = 3;  // suggest only close spellings: at most 2 edits
    for (const auto& cand : known_) {
      if (rejected_.count(cand)) continue;
      const std::size_t d = edit_distance(name, cand);
      if (d < best_d) {
        best_d = d;
        best = cand;
      }
    }
    std::string msg = "unknown key";
    if (!best.empty()) msg += "; did you mean '" + best + "'?";
    msg += " (allowed here: " + allowed + ")";
    sink_->add(k.source(), key_path(name), msg);
  }
}

std::optional<toml::table> parse_toml_text(const std::string& text, const std::filesystem::path& path,
                                           std::string_view what, PlanErrorSink& sink,
                                           std::vector<PlanError>& errors) {
  if (const auto bad = input::first_text_issue(text)) {
    errors.push_back({path.string(), static_cast<int>(bad->line), static_cast<int>(bad->column), "",
                      bad->message + "; " + std::string(what) +
                          " is UTF-8 text without control characters (TAB and line ends allowed)"});
    return std::nullopt;
  }
  try {
    return toml::parse(std::string_view(text), std::string_view(path.string()));
  } catch (const toml::parse_error& e) {
    sink.add(e.source(), "", "TOML syntax error: " + std::string(e.description()));  // sink escapes it
    errors = sink.take();
    return std::nullopt;
  }
}

}  // namespace ats::station
