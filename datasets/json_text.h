// Parsing JSON text with the place of every error: "file:line:column".
//
// nlohmann's own messages give a byte offset for syntax errors and nothing
// at all for a number that overflows a double ("1e999": out_of_range 406);
// both become InputError naming file:line:column, the key the value belongs
// to and the text as written, under the finite-number rule's words
// (datasets/number_rule.h).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace ankletune::datasets {

// Throws InputError on malformed JSON or an overflowing number.
nlohmann::json ParseJsonText(const std::string& text, const std::string& name);

// "line:column" (1-based) of the 0-based byte offset `byte` in `text`.
std::string LineColumn(const std::string& text, size_t byte);

}  // namespace ankletune::datasets
