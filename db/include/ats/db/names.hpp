// names.hpp — the one wording of "not found" in ATS, with "did you mean" suggestions.
//
//   run 99 not found in out/ats.db (it holds runs 1 to 4)
//   device 'SN-009' not found in out/ats.db; did you mean 'SN-0009'?
//   lot 'L7' not found in out/ats.db; did you mean 'L-7', 'L-17'?
//
// Every ats::db lookup that fails with ErrorCode::not_found uses these messages, so a
// serial mistyped in `ats report`, `ats fit`, `ats export` or `ats trend` reads the same.
// Suggestions are the stored names closest to the key by edit distance (optimal string
// alignment: insertions, deletions, substitutions and swaps of neighbours, case ignored):
// those at the smallest distance found, if it is at most max(1, |key| / 3) edits.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/error.hpp"
#include "ats/db/records.hpp"

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace ats::db {

/// Edit distance (optimal string alignment, ASCII case ignored) between a and b.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// Up to `max` candidates at the smallest edit distance from `word`, in candidate order,
/// when that distance is at most max(1, |word| / 3); else none. "TG-001" among TG-0001,
/// TG-0002 gives only TG-0001 (1 edit; TG-0002 is 2).
std::vector<std::string> closest_names(std::string_view word, const std::vector<std::string>& candidates,
                                       std::size_t max = 3);

/// "; did you mean 'A', 'B'?" for a non-empty list, "" for an empty one.
std::string did_you_mean(const std::vector<std::string>& near);

/// The words of every not-found name, for any store (a file, the central server):
/// "<kind> 'KEY' not found in STORE" + did_you_mean(closest_names(key, stored)).
std::string not_found_message(std::string_view kind, std::string_view key, std::string_view store,
                              const std::vector<std::string>& stored);

/// "parameter 'P' not found for <scope>[ 'KEY'] in STORE[; did you mean 'X'?] (available: A, B)"
/// — a trend parameter the selection does not have; `available` are the ones it has.
std::string parameter_not_found_message(std::string_view parameter, std::string_view scope, std::string_view key,
                                        std::string_view store, const std::vector<std::string>& available);

/// What a name lookup is about.
enum class NameKind { device, lot, station };

/// not_found: "<kind> 'KEY' not found in FILE" + "; did you mean 'A', 'B'?" from the store's
/// serials / lot names / station names (no suggestion when the store cannot be read).
Error name_not_found(Database& db, NameKind kind, std::string_view key);

/// not_found: "<what> ID not found in FILE (it holds <what>s A to B)" for run / fit ids;
/// `table` is the table the ids live in ("runs", "fits"), `what` the word ("run", "fit").
Error id_not_found(Database& db, std::string_view what, std::string_view table, RowId id);

}  // namespace ats::db
