// plan_toml_reader.hpp — typed, error-collecting reads from a toml++ table.
//
// Used by the plan loader (and usable by any other TOML file reader): each
// read names the key it wants, the type, unit and range expected, and a
// default when the key is optional. A problem never stops the reading: it is
// recorded as a PlanError with the value's (or the table's) source position,
// and the read returns the default (or nothing). finish() reports every key
// of the table that no read asked for, with the nearest allowed spelling.
#pragma once

#include "ats/station/plan/plan.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station {

/// Collects errors for one file and remembers where each dotted key was read.
class PlanErrorSink {
 public:
  explicit PlanErrorSink(std::string file) : file_(std::move(file)) {}

  /// Key and message are stored printable (input::printable): a value quoted in a
  /// message never brings a raw newline, control character or invalid byte along.
  void add(const toml::source_region& where, std::string key, std::string message);
  /// Error at the position recorded for `key`, or failing that its closest recorded
  /// parent, or failing that `fallback_key` (or its parents), else the top of the file
  /// (line 1): every error of a parsed plan has a line. Use `fallback_key` for a
  /// default whose section is absent, naming the table that makes it wrong.
  void add_at(const std::string& key, std::string message, const std::string& fallback_key = "");
  /// True when a position was recorded for exactly `key` (the key is in the file).
  bool has_position(const std::string& key) const { return positions_.count(key) > 0; }
  void remember(const std::string& key, const toml::source_region& where);

  const std::string& file() const { return file_; }
  bool empty() const { return errors_.empty(); }
  std::size_t count() const { return errors_.size(); }
  /// True when no error was added since count() returned `before`.
  bool clean_since(std::size_t before) const { return errors_.size() == before; }
  /// Errors sorted by line then column, duplicates removed.
  std::vector<PlanError> take();

 private:
  std::string file_;
  std::vector<PlanError> errors_;
  std::map<std::string, toml::source_position> positions_;
};

/// What a number must be. `what` reads as a noun phrase: "a number of ohms".
struct NumberRule {
  std::string what;
  std::optional<double> min;
  bool min_open = false;  ///< true: value > min, false: value >= min
  std::optional<double> max;
  bool max_open = false;  ///< true: value < max, false: value <= max
  bool integer = false;   ///< a TOML integer is required (a float is a type error)

  /// " > 0", " in [1, 247]", "" ...
  std::string range_text() const;
  bool admits(double v) const;
};

NumberRule positive(std::string what);                                 ///< > 0
NumberRule non_negative(std::string what);                             ///< >= 0
NumberRule in_range(std::string what, double min_v, double max_v);     ///< [min, max]
NumberRule int_in_range(std::string what, long long min_v, long long max_v);

/// Reader of one table; every get_* marks its key as known.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string prefix, PlanErrorSink& sink);

  const toml::table& table() const { return *table_; }
  const std::string& prefix() const { return prefix_; }
  std::string key_path(std::string_view key) const;
  bool has(std::string_view key) const;

  std::optional<double> number(std::string_view key, const NumberRule& rule);
  double number_or(std::string_view key, double fallback, const NumberRule& rule);
  std::optional<double> required_number(std::string_view key, const NumberRule& rule);

  std::optional<long long> integer(std::string_view key, const NumberRule& rule);
  int integer_or(std::string_view key, int fallback, const NumberRule& rule);
  std::optional<int> required_integer(std::string_view key, const NumberRule& rule);

  std::optional<bool> boolean(std::string_view key);
  bool boolean_or(std::string_view key, bool fallback);

  /// Non-empty string (after trimming) unless allow_empty; one line of UTF-8 without
  /// control characters (a "\u0000" escape in TOML is refused here, with its position).
  std::optional<std::string> string(std::string_view key, std::string_view what, bool allow_empty = false);
  std::optional<std::string> required_string(std::string_view key, std::string_view what);

  /// One of `choices`; returns the index into choices.
  std::optional<std::size_t> choice(std::string_view key, const std::vector<std::string>& choices);

  /// Array of numbers, each checked against `rule`.
  std::optional<std::vector<double>> number_list(std::string_view key, const NumberRule& rule);
  std::optional<std::vector<int>> integer_list(std::string_view key, const NumberRule& rule);

  /// Sub-table (a [section] or inline table). nullptr when absent (then an
  /// error if `required`) or not a table (always an error).
  const toml::table* sub_table(std::string_view key, bool required);
  /// Array of tables ([[key]]); empty when absent (an error if `required`).
  std::vector<const toml::table*> table_array(std::string_view key, bool required);

  /// Mark a key as allowed without reading it (read elsewhere).
  void allow(std::string_view key) { known_.insert(std::string(key)); }
  /// Report a key that is present but not allowed in this context.
  void reject(std::string_view key, const std::string& message);
  /// Error at this table's header.
  void error_here(const std::string& message);
  /// Error at the value of `key` (at this table's header when the key is absent).
  void error_at(std::string_view key, const std::string& message);
  /// Error that `key` is missing, at this table's header.
  void missing(std::string_view key, const std::string& expected);

  /// Report every key no read asked for (call once, after all reads).
  void finish();

 private:
  const toml::node* find(std::string_view key);
  void type_error(std::string_view key, const toml::node& node, const std::string& expected);

  const toml::table* table_;
  std::string prefix_;
  PlanErrorSink* sink_;
  std::set<std::string> known_;
  std::set<std::string> rejected_;
};

/// Short text of a TOML value for messages: `-5`, `"abc"`, `a table`, ...
std::string describe_node(const toml::node& node);

/// Edit distance (Levenshtein), used to suggest the nearest allowed key.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The TOML document in `text` (the contents of `path`), read as a file a person
/// wrote: first checked as UTF-8 text without control characters (TAB and line ends
/// allowed) — before TOML, because toml++ reports an invalid byte on the wrong line,
/// and a control character in a comment passes TOML but is no text a person wrote —
/// then parsed. `what` names the kind of file in the message ("a plan", "a station file").
/// nullopt with exactly one error appended to `errors` when it cannot be:
///   - not text: at the offence's line:column, "<input::first_text_issue's message>;
///     <what> is UTF-8 text without control characters (TAB and line ends allowed)";
///   - a TOML syntax error: "TOML syntax error: <toml++'s description>" at toml++'s
///     position (added through `sink`, which escapes it; `sink` is emptied).
std::optional<toml::table> parse_toml_text(const std::string& text, const std::filesystem::path& path,
                                           std::string_view what, PlanErrorSink& sink,
                                           std::vector<PlanError>& errors);

}  // namespace ats::station
