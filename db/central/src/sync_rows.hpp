// sync_rows.hpp — station rows as values, their central form, and id maps (internal to
// the sync). A value travels as text: its central form is what the server stores and
// what it gives back, so "the same on both sides" is a text comparison — except reals,
// compared as IEEE doubles (the server and std::to_chars may choose different but
// equally exact spellings).
#pragma once

#include "ats/db/central/connection.hpp"
#include "ats/db/central/sync_spec.hpp"
#include "ats/db/statement.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace ats::db::central::detail {

/// One station value. text holds text, blob bytes and timestamps.
struct Value {
  bool null = true;
  std::int64_t integer = 0;
  double real = 0.0;
  std::string text;
};
using Row = std::vector<Value>;

/// Column `col` of the current row of `st`, read as `c.type`.
Value read_value(const db::Statement& st, int col, const SyncColumn& c);
/// Every column of `table` from the current row, starting at column `first`.
Row read_row(const db::Statement& st, const SyncTable& table, int first = 0);

/// Station id → central id, per carried table ("stations", "lots", "devices", "runs", "fits").
class IdMaps {
 public:
  void set(std::string_view table, std::int64_t station_id, std::int64_t central_id);
  std::optional<std::int64_t> find(std::string_view table, std::int64_t station_id) const;
  void erase(std::string_view table, std::int64_t station_id);

 private:
  std::unordered_map<std::string, std::unordered_map<std::int64_t, std::int64_t>> maps_;
};

/// The central text of `v` for column `c` (nullopt = NULL): ids mapped through `maps`,
/// timestamps canonical (canonical_utc), reals shortest round-trip, blobs as bytea hex.
/// Fails (internal) when a mapped id has no central id yet.
Result<Param> central_text(const SyncColumn& c, const Value& v, const IdMaps& maps);

/// Append `v` as one COPY text field (no separator).
Status append_copy_field(std::string& out, const SyncColumn& c, const Value& v, const IdMaps& maps);

/// The SQL type a parameter of this column is cast to: "bigint", "double precision", ….
std::string_view sql_type(ColumnType t);

/// "c1::text, ats_iso(c2), …" of a table's columns as the central store gives them back
/// for comparison (prefix e.g. "r.").
std::string central_select_list(const SyncTable& table, std::string_view prefix = {});

/// True when the station value (mapped) equals the central text from central_select_list.
bool same_value(const SyncColumn& c, const Value& local, const IdMaps& maps, const std::optional<std::string>& central);

/// The first column that differs between a station row and the central row `r` of
/// `rows` (read from column `first` on), as "field: station 'x', central 'y'"; "" = equal.
std::string first_difference(const SyncTable& table, const Row& local, const IdMaps& maps, const Rows& rows, int r,
                             int first = 0);

/// A station timestamp as the central store prints it: "YYYY-MM-DDTHH:MM:SS.mmmZ" (UTC).
/// Accepts the forms stations write ("…T…Z", "… …", ±HH:MM offsets, a date alone, up to
/// 6 fractional digits, cut to milliseconds as the server's text is); nullopt when the
/// text is not a timestamp.
std::optional<std::string> canonical_utc(std::string_view text);

/// "a", NULL, "b" → {"a",NULL,"b"}: an array literal for a $1::type[] parameter.
std::string array_literal(const std::vector<Param>& items);

/// For messages: a value shortened to 60 characters.
std::string shown(const std::optional<std::string>& text);

}  // namespace ats::db::central::detail
