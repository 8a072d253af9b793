// harness.cpp — what every fuzz target shares.
#include "harness.hpp"

#include "ats/input/text.hpp"

namespace ats::fuzz {

void require_one_line(std::string_view text, const std::string& what) {
  if (const auto issue = input::first_text_issue(text, input::kOneLine))
    throw Violation(what + " is not one printable line (" + issue->message + "): " + input::printable(text));
}

}  // namespace ats::fuzz
