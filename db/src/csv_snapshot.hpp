// csv_snapshot.hpp — internal: the plan snapshot (TOML) of an imported run.
#pragma once

#include "ats/db/csv_import.hpp"

#include <string>
#include <string_view>

namespace ats::db::detail {

/// The TOML line that carries the content hash; an imported run whose
/// plan_toml contains it has the same content (duplicate detection).
std::string content_hash_line(std::string_view hash);

/// TOML text describing an import: [import] with file, hash, sizes, columns
/// and how absent columns were stored, then one [[import.device]] per device.
std::string import_snapshot_toml(const CsvCheck& check, std::string_view source_file, std::size_t bytes,
                                 std::string_view imported_at_utc, bool started_at_given);

}  // namespace ats::db::detail
