// espec_protocol.cpp — TOML protocol files → EspecProtocol (format: docs/chamber-protocols.md).
#include "ats/thermal/espec_protocol.hpp"

#include "ats/input/file.hpp"
#include "ats/input/number_text.hpp"
#include "ats/input/text.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

namespace ats::thermal {

double EspecProtocol::setpoint_step_c() const { return std::pow(10.0, -setpoint_decimals); }

namespace espec_protocol_file {

/// One table of the file, read key by key; the first problem ends the parse.
class Fields {
 public:
  Fields(const std::string& file, const toml::table& t, std::string name) : file_(file), t_(t), name_(std::move(name)) {}

  /// "<file>:<line>: <table>.<key>: <what>" as a fatal Error (printable, one line).
  Error error(const toml::source_region& where, const std::string& key, const std::string& what) const {
    return Error{OutcomeKind::fatal, input::printable(file_ + ":" + std::to_string(where.begin.line) + ": " + name_ +
                                                     (key.empty() ? "" : "." + key) + ": " + what)};
  }
  Error error(const std::string& key, const std::string& what) const {
    const auto* n = t_.get(key);
    return error(n ? n->source() : t_.source(), key, what);
  }

  std::optional<Error> unknown_keys(const std::set<std::string>& allowed) const {
    for (auto&& [k, v] : t_) {
      if (allowed.count(std::string(k.str()))) continue;
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      return error(k.source(), std::string(k.str()), "unknown key (expected one of: " + list + ")");
    }
    return std::nullopt;
  }

  Result<std::string> text(const std::string& key, std::optional<std::string> fallback = std::nullopt) const {
    const auto* n = t_.get(key);
    if (!n) {
      if (fallback) return *fallback;
      return std::unexpected(error(key, "missing (expected a string)"));
    }
    if (!n->is_string()) return std::unexpected(error(key, "expected a string"));
    std::string v = n->value<std::string>().value();
    if (const auto problem = input::one_line_problem(v))
      return std::unexpected(error(key, "expected one line without control characters: " + *problem));
    return v;
  }

  Result<std::string> word(const std::string& key, const std::vector<std::string>& words,
                           std::optional<std::string> fallback) const {
    std::string list;
    for (const auto& w : words) list += (list.empty() ? "" : " | ") + ("\"" + w + "\"");
    if (!t_.get(key) && !fallback) return std::unexpected(error(key, "missing (expected " + list + ")"));
    auto v = text(key, fallback);
    if (!v) return std::unexpected(error(key, "expected " + list));
    if (std::find(words.begin(), words.end(), *v) == words.end())
      return std::unexpected(error(key, "expected " + list + ", got \"" + *v + "\""));
    return v;
  }

  Result<bool> boolean(const std::string& key, std::optional<bool> fallback) const {
    const auto* n = t_.get(key);
    if (!n && fallback) return *fallback;
    if (!n || !n->is_boolean()) return std::unexpected(error(key, std::string(n ? "" : "missing (") + "expected true | false" + (n ? "" : ")")));
    return n->value<bool>().value();
  }

  Result<double> number(const std::string& key, double lo, double hi, const std::string& what) const {
    const auto* n = t_.get(key);
    if (!n) return std::unexpected(error(key, "missing (expected " + what + ")"));
    if (!n->is_number()) return std::unexpected(error(key, "expected " + what));
    const double v = n->value<double>().value();
    if (!(v >= lo && v <= hi))
      return std::unexpected(error(key, "expected " + what + " in " + fmt(lo) + ".." + fmt(hi) + ", got " + fmt(v)));
    return v;
  }

  Result<int> integer(const std::string& key, int lo, int hi, int fallback) const {
    const auto* n = t_.get(key);
    if (!n) return fallback;
    if (!n->is_integer()) return std::unexpected(error(key, "expected an integer"));
    const auto v = n->value<std::int64_t>().value();
    if (v < lo || v > hi)
      return std::unexpected(error(key, "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                                            ", got " + std::to_string(v)));
    return static_cast<int>(v);
  }

  static std::string fmt(double v) { return input::number_text("%g", v); }

 private:
  const std::string& file_;
  const toml::table& t_;
  std::string name_;
};

/// Keep r's value in `out`, or its error in `first` — unless an earlier read
/// failed: the parse reports the first problem only.
template <class T, class U>
void take(Result<T>&& r, U& out, std::optional<Error>& first) {
  if (first) return;
  if (r) out = std::move(*r);
  else first = r.error();
}

Result<const toml::table*> table(const std::string& file, const toml::table& root, const std::string& name) {
  const auto* t = root.get_as<toml::table>(name);
  if (!t) return std::unexpected(Fields(file, root, "(top level)").error(root.source(), "", "missing table [" + name + "]"));
  return t;
}

Result<EspecProtocol> parse(std::string_view text, const std::string& file) {
  if (const auto bad = input::first_text_issue(text))
    return fatal(file + ':' + std::to_string(bad->line) + ':' + std::to_string(bad->column) + ": " + bad->message +
                 "; a protocol file is UTF-8 text without control characters");
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    return fatal(input::printable(file + ':' + std::to_string(e.source().begin.line) + ": " + std::string(e.description())));
  }
  EspecProtocol p;
  std::optional<Error> err;  // the first problem; later reads are skipped
  if ((err = Fields(file, root, "(top level)").unknown_keys({"controller", "temperature", "modes", "identity"})))
    return std::unexpected(*err);

  auto ct = table(file, root, "controller");
  if (!ct) return std::unexpected(ct.error());
  const Fields c(file, **ct, "controller");
  err = c.unknown_keys({"protocol", "model", "source", "verified", "notes"});
  std::string protocol, notes;
  take(c.word("protocol", {"espec"}, std::nullopt), protocol, err);
  take(c.text("model"), p.model, err);
  take(c.text("source"), p.source, err);
  take(c.text("notes", std::string()), notes, err);
  if (!err && !(*ct)->get("verified"))
    err = c.error("verified", "missing (expected true | false: false until checked against the manual)");
  take(c.boolean("verified", std::nullopt), p.verified, err);
  if (err) return std::unexpected(*err);

  auto tt = table(file, root, "temperature");
  if (!tt) return std::unexpected(tt.error());
  const Fields t(file, **tt, "temperature");
  err = t.unknown_keys({"range_min_c", "range_max_c", "setpoint_decimals"});
  take(t.number("range_min_c", -100.0, 200.0, "a temperature in °C"), p.range_min_c, err);
  take(t.number("range_max_c", -100.0, 200.0, "a temperature in °C"), p.range_max_c, err);
  if (!err && !(p.range_min_c < p.range_max_c))
    err = t.error("range_max_c", "must be above range_min_c (" + Fields::fmt(p.range_min_c) + " °C)");
  take(t.integer("setpoint_decimals", 0, 3, 1), p.setpoint_decimals, err);
  if (err) return std::unexpected(*err);

  auto mt = table(file, root, "modes");
  if (!mt) return std::unexpected(mt.error());
  const Fields m(file, **mt, "modes");
  err = m.unknown_keys({"run", "stop", "remote_restore"});
  take(m.word("run", {"CONSTANT"}, std::nullopt), p.run_mode, err);
  take(m.word("stop", {"STANDBY", "OFF"}, std::nullopt), p.stop_mode, err);
  take(m.boolean("remote_restore", true), p.remote_restore, err);
  if (err) return std::unexpected(*err);

  if (root.get("identity")) {
    auto it = table(file, root, "identity");
    if (!it) return std::unexpected(it.error());
    const Fields id(file, **it, "identity");
    err = id.unknown_keys({"query"});
    take(id.text("query", std::string("ROM?")), p.identity_query, err);
    if (!err && (p.identity_query.size() < 2 || p.identity_query.back() != '?'))
      err = id.error("query", "expected a query command ending in '?', e.g. \"ROM?\", got \"" + p.identity_query + "\"");
    if (err) return std::unexpected(*err);
  }
  return p;
}


}  // namespace espec_protocol_file

Result<EspecProtocol> parse_espec_protocol(std::string_view toml_text, const std::string& source_name) {
  return espec_protocol_file::parse(toml_text, source_name);
}

Result<EspecProtocol> load_espec_protocol(const std::string& path) {
  auto text = input::read_regular_file(path, input::kMaxConfigFileBytes);
  if (!text) return fatal(path + ": cannot read protocol file: " + text.error().message);
  auto r = parse_espec_protocol(*text, path);
  if (!r) return r;
  r->name = std::filesystem::path(path).stem().string();
  r->file = path;
  return r;
}

std::string builtin_protocol_dir() { return std::string(ATS_SOURCE_DIR) + "/thermal/protocols"; }

}  // namespace ats::thermal
