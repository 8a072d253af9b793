// names.cpp — not-found messages and suggestions (see ats/db/names.hpp).
#include "ats/db/names.hpp"

#include "ats/db/statement.hpp"

#include <algorithm>
#include <cctype>

namespace ats::db {
namespace {

char lower(char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); }

std::string_view kind_word(NameKind k) {
  switch (k) {
    case NameKind::device: return "device";
    case NameKind::lot: return "lot";
    case NameKind::station: return "station";
  }
  return "name";
}

std::vector<std::string> stored_names(Database& db, NameKind k) {
  const char* sql = k == NameKind::device ? "SELECT serial FROM devices ORDER BY serial"
                    : k == NameKind::lot  ? "SELECT name FROM lots ORDER BY name"
                                          : "SELECT name FROM stations ORDER BY name";
  std::vector<std::string> out;
  auto st = Statement::prepare(db, sql);
  if (!st) return out;
  while (st.value().step_row()) out.push_back(st.value().column_text(0));
  return out;
}

}  // namespace

// d[i][j] = min(d[i−1][j] + 1, d[i][j−1] + 1, d[i−1][j−1] + (a_i ≠ b_j),
//               d[i−2][j−2] + 1 if a_i = b_{j−1} and a_{i−1} = b_j)
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::vector<std::string> closest_names(std::string_view word, const std::vector<std::string>& candidates,
                                       std::size_t max) {
  std::size_t best = std::max<std::size_t>(1, word.size() / 3);  // the farthest allowed
  std::vector<std::string> out;
  for (const std::string& c : candidates) {
    const std::size_t dist = edit_distance(word, c);
    if (dist > best) continue;
    if (dist < best) {
      best = dist;
      out.clear();
    }
    if (out.size() < max) out.push_back(c);
  }
  return out;
}

std::string did_you_mean(const std::vector<std::string>& near) {
  if (near.empty()) return "";
  std::string s = "; did you mean ";
  for (std::size_t i = 0; i < near.size(); ++i) s += (i ? ", '" : "'") + near[i] + "'";
  return s + "?";
}

std::string not_found_message(std::string_view kind, std::string_view key, std::string_view store,
                              const std::vector<std::string>& stored) {
  return std::string(kind) + " '" + std::string(key) + "' not found in " + std::string(store) +
         did_you_mean(closest_names(key, stored));
}

std::string parameter_not_found_message(std::string_view parameter, std::string_view scope, std::string_view key,
                                        std::string_view store, const std::vector<std::string>& available) {
  std::string msg = "parameter '" + std::string(parameter) + "' not found for " + std::string(scope) +
                    (key.empty() ? "" : " '" + std::string(key) + "'") + " in " + std::string(store) +
                    did_you_mean(closest_names(parameter, available, 1)) + " (available: ";
  for (std::size_t i = 0; i < available.size(); ++i) msg += (i ? ", " : "") + available[i];
  return msg + ")";
}

Error name_not_found(Database& db, NameKind kind, std::string_view key) {
  const std::string msg = not_found_message(kind_word(kind), key, db.path().string(), stored_names(db, kind));
  return Error{ErrorCode::not_found, msg};
}

Error id_not_found(Database& db, std::string_view what, std::string_view table, RowId id) {
  std::string msg = std::string(what) + " " + std::to_string(id) + " not found in " + db.path().string();
  auto lo = db.query_int("SELECT coalesce(min(id), 0) FROM " + std::string(table));
  auto hi = db.query_int("SELECT coalesce(max(id), 0) FROM " + std::string(table));
  if (lo && hi) {
    if (hi.value() == 0) msg += " (it holds no " + std::string(what) + "s)";
    else if (lo.value() == hi.value()) msg += " (it holds " + std::string(what) + " " + std::to_string(lo.value()) + ")";
    else msg += " (it holds " + std::string(what) + "s " + std::to_string(lo.value()) + " to " + std::to_string(hi.value()) + ")";
  }
  return Error{ErrorCode::not_found, msg};
}

}  // namespace ats::db
