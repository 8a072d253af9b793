// json_output.hpp — the text of a --json document, which never throws.
//
// nlohmann::json::dump() throws type_error 316 on a string that is not UTF-8. Every
// text ATS stores is checked when it comes in (docs/cli.md "Bad input"), but a store
// written by an older ATS, or by hand, may still hold such a string: a --json reader
// then gets U+FFFD in its place, never a crash after work was done.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace ats::app {

/// `doc` as JSON text (indent < 0: one line), invalid UTF-8 replaced by U+FFFD.
inline std::string json_text(const nlohmann::json& doc, int indent = 2) {
  return doc.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace ats::app
