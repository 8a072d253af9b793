// sync_rows.cpp — values, central text, id maps (see sync_rows.hpp).
#include "sync_rows.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace ats::db::central::detail {
namespace {

bool digits(std::string_view s, std::size_t at, std::size_t n) {
  if (at + n > s.size()) return false;
  for (std::size_t i = at; i < at + n; ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

int number(std::string_view s, std::size_t at, std::size_t n) {
  int v = 0;
  std::from_chars(s.data() + at, s.data() + at + n, v);
  return v;
}

std::string lowercase(std::string s) {
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return s;
}

double parse_real(std::string_view text) {
  double v = 0.0;
  std::from_chars(text.data(), text.data() + text.size(), v);
  return v;
}

}  // namespace

Value read_value(const db::Statement& st, int col, const SyncColumn& c) {
  Value v;
  if (st.column_is_null(col)) return v;
  v.null = false;
  switch (c.type) {
    case ColumnType::integer: v.integer = st.column_int(col); break;
    case ColumnType::real: v.real = st.column_double(col); break;
    case ColumnType::blob: v.text = st.column_blob_string(col); break;
    case ColumnType::text:
    case ColumnType::uuid:
    case ColumnType::timestamp: v.text = st.column_text(col); break;
  }
  return v;
}

Row read_row(const db::Statement& st, const SyncTable& table, int first) {
  Row r;
  r.reserve(table.columns.size());
  for (std::size_t i = 0; i < table.columns.size(); ++i)
    r.push_back(read_value(st, first + static_cast<int>(i), table.columns[i]));
  return r;
}

void IdMaps::set(std::string_view table, std::int64_t station_id, std::int64_t central_id) {
  maps_[std::string(table)][station_id] = central_id;
}

std::optional<std::int64_t> IdMaps::find(std::string_view table, std::int64_t station_id) const {
  auto t = maps_.find(std::string(table));
  if (t == maps_.end()) return std::nullopt;
  auto i = t->second.find(station_id);
  if (i == t->second.end()) return std::nullopt;
  return i->second;
}

void IdMaps::erase(std::string_view table, std::int64_t station_id) {
  if (auto t = maps_.find(std::string(table)); t != maps_.end()) t->second.erase(station_id);
}

Result<Param> central_text(const SyncColumn& c, const Value& v, const IdMaps& maps) {
  if (v.null) return Param{};
  switch (c.type) {
    case ColumnType::integer: {
      std::int64_t out = v.integer;
      if (!c.maps_to.empty()) {
        auto m = maps.find(c.maps_to, v.integer);
        if (!m)
          return std::unexpected(Error{ErrorCode::internal,
                                       std::string(c.name) + " = " + std::to_string(v.integer) + ": that " +
                                           std::string(c.maps_to) + " row has no central id yet",
                                       {}});
        out = *m;
      }
      return Param{std::to_string(out)};
    }
    case ColumnType::real: return Param{real_text(v.real)};
    case ColumnType::text: return Param{v.text};
    case ColumnType::uuid: return Param{lowercase(v.text)};
    case ColumnType::timestamp: return Param{canonical_utc(v.text).value_or(v.text)};
    case ColumnType::blob: {
      std::string hex;
      copy_bytea_field(hex, v.text);  // "\\x…": COPY-escaped; a parameter wants one backslash
      return Param{hex.substr(1)};
    }
  }
  return Param{};
}

Status append_copy_field(std::string& out, const SyncColumn& c, const Value& v, const IdMaps& maps) {
  if (v.null) {
    copy_null_field(out);
    return {};
  }
  switch (c.type) {
    case ColumnType::real: copy_real_field(out, v.real); return {};
    case ColumnType::integer:
      if (c.maps_to.empty()) {
        copy_integer_field(out, v.integer);
        return {};
      }
      break;
    case ColumnType::blob: copy_bytea_field(out, v.text); return {};
    case ColumnType::text: copy_text_field(out, v.text); return {};
    case ColumnType::uuid:
    case ColumnType::timestamp: break;
  }
  auto t = central_text(c, v, maps);
  if (!t) return std::unexpected(t.error());
  copy_text_field(out, **t);
  return {};
}

std::string_view sql_type(ColumnType t) {
  switch (t) {
    case ColumnType::integer: return "bigint";
    case ColumnType::real: return "double precision";
    case ColumnType::text: return "text";
    case ColumnType::uuid: return "uuid";
    case ColumnType::blob: return "bytea";
    case ColumnType::timestamp: return "timestamptz";
  }
  return "text";
}

std::string central_select_list(const SyncTable& table, std::string_view prefix) {
  std::string out;
  for (const auto& c : table.columns) {
    if (!out.empty()) out += ", ";
    const std::string col = std::string(prefix) + std::string(c.name);
    out += c.type == ColumnType::timestamp ? "ats_iso(" + col + ")" : col + "::text";
  }
  return out;
}

bool same_value(const SyncColumn& c, const Value& local, const IdMaps& maps, const std::optional<std::string>& central) {
  if (local.null || !central) return local.null && !central;
  if (c.type == ColumnType::real) {
    const double a = local.real, b = parse_real(*central);
    return a == b || (std::isnan(a) && std::isnan(b));
  }
  auto t = central_text(c, local, maps);
  return t && *t == central;
}

std::string first_difference(const SyncTable& table, const Row& local, const IdMaps& maps, const Rows& rows, int r,
                             int first) {
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    const auto& c = table.columns[i];
    const auto central = rows.opt_text(r, first + static_cast<int>(i));
    if (same_value(c, local[i], maps, central)) continue;
    auto mine = central_text(c, local[i], maps);
    return std::string(c.name) + ": station " + shown(mine ? *mine : Param{"(unmapped)"}) + ", central " +
           shown(central);
  }
  return "";
}

std::optional<std::string> canonical_utc(std::string_view s) {
  // YYYY-MM-DD
  if (!digits(s, 0, 4) || s.size() < 10 || s[4] != '-' || !digits(s, 5, 2) || s[7] != '-' || !digits(s, 8, 2))
    return std::nullopt;
  std::tm tm{};
  tm.tm_year = number(s, 0, 4) - 1900;
  tm.tm_mon = number(s, 5, 2) - 1;
  tm.tm_mday = number(s, 8, 2);
  int ms = 0;
  long offset_s = 0;
  std::size_t i = 10;
  if (i < s.size()) {
    if ((s[i] != 'T' && s[i] != ' ') || !digits(s, i + 1, 2) || s.size() < i + 9 || s[i + 3] != ':' ||
        !digits(s, i + 4, 2) || s[i + 6] != ':' || !digits(s, i + 7, 2))
      return std::nullopt;
    tm.tm_hour = number(s, i + 1, 2);
    tm.tm_min = number(s, i + 4, 2);
    tm.tm_sec = number(s, i + 7, 2);
    i += 9;
    if (i < s.size() && s[i] == '.') {
      std::size_t n = 0;
      while (i + 1 + n < s.size() && s[i + 1 + n] >= '0' && s[i + 1 + n] <= '9') ++n;
      if (n == 0 || n > 9) return std::nullopt;
      std::string frac(s.substr(i + 1, n));
      frac.resize(3, '0');  // milliseconds, cut (the server's ats_iso() cuts too)
      ms = number(frac, 0, 3);
      i += 1 + n;
    }
    if (i < s.size()) {
      if (s[i] == 'Z' && i + 1 == s.size()) {
        i += 1;
      } else if ((s[i] == '+' || s[i] == '-') && digits(s, i + 1, 2)) {
        const int sign = s[i] == '+' ? 1 : -1;
        const int hh = number(s, i + 1, 2);
        int mm = 0;
        std::size_t end = i + 3;
        if (end < s.size() && s[end] == ':') ++end;
        if (digits(s, end, 2)) {
          mm = number(s, end, 2);
          end += 2;
        }
        if (end != s.size()) return std::nullopt;
        offset_s = sign * (hh * 3600L + mm * 60L);
        i = end;
      } else {
        return std::nullopt;
      }
    }
  }
  if (i != s.size()) return std::nullopt;
  const std::time_t t = ::timegm(&tm) - offset_s;
  std::tm out{};
  ::gmtime_r(&t, &out);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", out.tm_year + 1900, out.tm_mon + 1,
                out.tm_mday, out.tm_hour, out.tm_min, out.tm_sec, ms);
  return std::string(buf);
}

std::string array_literal(const std::vector<Param>& items) {
  std::string out = "{";
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (k) out += ',';
    if (!items[k]) {
      out += "NULL";
      continue;
    }
    out += '"';
    for (char c : *items[k]) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    out += '"';
  }
  return out + "}";
}

std::string shown(const std::optional<std::string>& text) {
  if (!text) return "NULL";
  std::string s = *text;
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return "'" + s + "'";
}

}  // namespace ats::db::central::detail
