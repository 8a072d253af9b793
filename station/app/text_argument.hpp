// text_argument.hpp — names given on the command line are text a person can read.
//
// A serial number, lot, station, model or operator name given as an argument is
// stored, matched against the store and printed: it must be one line of UTF-8
// without control characters (input/text.hpp), like the same names read from files.
// Refused values exit 2 (usage) before anything is opened:
//   ats export: --device: character 2 is the control character U+0009 (TAB); expected one line ...
#pragma once

#include "ats/input/text.hpp"

#include <CLI/CLI.hpp>

#include <string>

namespace ats::app {

/// CLI11 check (`->check(text_argument())`) for a name given as an argument.
inline CLI::Validator text_argument() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        if (const auto problem = input::one_line_problem(value))
          return *problem + "; expected one line of UTF-8 text without control characters";
        return "";
      },
      "TEXT", "text");
}

}  // namespace ats::app
