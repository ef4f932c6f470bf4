// The named constants of a parameter set's generated header, in one list:
// what every header form writes (`export --format header`) and what a header
// read back must agree with. A header carries the image bytes (kImage, what
// the device loads) and, for firmware code that wants them by name, the
// schema, set id, generation, CRC-32, firmware range and the tables; a hand
// edit of one of those without the image (kGeneration changed, kImage left
// alone) would make the two disagree, so a reader derives the expected
// constants from kImage and the firmware range and refuses any difference.
//
// Example (C++17 form):
//   for (const HeaderConstant& c : HeaderConstants(set)) text += FormatCppConstant(c);
//   CheckHeaderConstants(text, ReadBack(text), "fw.h");  // throws on a mismatch
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "deploy/parameter_set.h"

namespace ankletune::deploy {

struct HeaderConstant {
  std::string comment;              // written on the line(s) before it ("" for none)
  std::string type;                 // C type: uint8_t, uint16_t, uint32_t, int, float
  std::string name;                 // e.g. "kGeneration"
  std::vector<std::string> values;  // C literals ("7u", "0x1a2b3c4du", "0.5f")
  bool array = false;               // values[] rather than one value
  int per_line = 8;                 // array values per line
  int align = 0;                    // alignas(align) when > 0
};

// Every constant the header of `set` defines, in the order written.
std::vector<HeaderConstant> HeaderConstants(const ParameterSet& set);

// One constant as C++17: `inline constexpr T kName = v;` or an array.
std::string FormatCppConstant(const HeaderConstant& constant);

// One constant as C11 (and C++): `static const T ATTR kName = v;` or an
// array; `attribute` (e.g. an "unused" macro) stands before the name, and an
// alignment is written through the macro ANKLETUNE_PARAMETER_SET_ALIGNED,
// which the header defines (a GNU attribute, valid in C and C++).
std::string FormatCConstant(const HeaderConstant& constant, const std::string& attribute);

// The literal tokens of `name`'s definition in `text` (`name [N] = v;` or
// `= { a, b, ... };`), and the byte where the name stands; nothing when the
// header does not define it (a definition inside a comment does not
// count). Throws InputError (naming `where`, line and
// column) when it is defined twice or its value is not closed.
struct FoundConstant {
  std::vector<std::string> tokens;
  size_t offset = 0;
};
std::optional<FoundConstant> FindHeaderConstant(const std::string& text, const std::string& name,
                                                const std::string& where);

// Whether a literal of a header equals the expected one as a value of C
// type `type` (so 7, 7u and 0x7 are one integer, 0.5f and 5e-1f one float).
bool SameLiteral(const std::string& type, const std::string& found, const std::string& expected);

// Throws InputError naming `where`, the line and column, the constant, its
// value and the value kImage implies, when any of HeaderConstants(set) is
// missing from `text` or disagrees with it.
void CheckHeaderConstants(const std::string& text, const ParameterSet& set,
                          const std::string& where);

// "line:column" of a 1-based byte position in `text`.
std::string TextPosition(const std::string& text, size_t byte);

}  // namespace ankletune::deploy
