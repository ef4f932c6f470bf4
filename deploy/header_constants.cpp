// Named constants of a generated parameter header (see header_constants.h).
#include "deploy/header_constants.h"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "datasets/input_error.h"
#include "deploy/parameter_fields.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;
using datasets::InputError;

namespace {

std::string Hex32Literal(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08xu", v);
  return buf;
}

std::string FloatLiteral(float v) {
  std::string s = FormatNumber(static_cast<double>(v));
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

// "gait_lut" -> "GaitLut".
std::string Identifier(const std::string& name) {
  std::string out;
  bool upper = true;
  for (char ch : name) {
    if (ch == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(ch))) : ch;
    upper = false;
  }
  return out;
}

bool IdentifierChar(char ch) {
  return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_';
}

size_t SkipSpace(const std::string& text, size_t i) {
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  return i;
}

// `text` with its comments blanked out (same length, newlines kept): a
// constant commented out is not defined.
std::string WithoutComments(const std::string& text) {
  std::string out = text;
  for (size_t i = 0; i + 1 < out.size(); ++i) {
    if (out[i] == '"') {  // string literals (the static_assert messages) stay
      for (++i; i < out.size() && out[i] != '"' && out[i] != '\n'; ++i) {
        if (out[i] == '\\') ++i;
      }
      continue;
    }
    if (out[i] == '/' && out[i + 1] == '/') {
      for (; i < out.size() && out[i] != '\n'; ++i) out[i] = ' ';
    } else if (out[i] == '/' && out[i + 1] == '*') {
      const size_t end = out.find("*/", i + 2);
      const size_t stop = end == std::string::npos ? out.size() : end + 2;
      for (; i < stop; ++i) {
        if (out[i] != '\n') out[i] = ' ';
      }
      --i;
    }
  }
  return out;
}

}  // namespace

std::vector<HeaderConstant> HeaderConstants(const ParameterSet& set) {
  const c::ParameterBlock b = CanonicalBlock(set.block);
  std::vector<HeaderConstant> out;
  auto scalar = [&](const std::string& type, const std::string& name, const std::string& v,
                    const std::string& comment = "") {
    out.push_back({comment, type, name, {v}, false, 8, 0});
  };
  scalar("uint16_t", "kSchemaVersion", std::to_string(b.schema_version));
  scalar("uint32_t", "kParameterSetId", std::to_string(b.parameter_set_id) + "u");
  scalar("uint32_t", "kGeneration", std::to_string(b.generation) + "u");
  scalar("uint32_t", "kCrc32", Hex32Literal(b.crc32));
  scalar("uint32_t", "kFirmwareMin", Hex32Literal(set.firmware_min),
         "// Firmware versions the set is meant for (the push envelope's range).");
  scalar("uint32_t", "kFirmwareMax", Hex32Literal(set.firmware_max));
  c::ParameterBlock copy = b;
  for (const TableSpec& spec : TableSpecs()) {
    TableRef t = GetTable(&copy, spec);
    const std::string id = "k" + Identifier(spec.name);
    scalar("float", id + "XMin", FloatLiteral(t.x->min),
           "// " + std::string(spec.name) + " (SI): x min/step/count, " +
               (spec.two_d ? "y min/step/count, values[ix * y_count + iy]" : "values[ix]"));
    scalar("float", id + "XStep", FloatLiteral(t.x->step));
    scalar("int", id + "XCount", std::to_string(t.x->count));
    if (spec.two_d) {
      scalar("float", id + "YMin", FloatLiteral(t.y->min));
      scalar("float", id + "YStep", FloatLiteral(t.y->step));
      scalar("int", id + "YCount", std::to_string(t.y->count));
    }
    HeaderConstant values{"", "float", id + "Values", {}, true, 8, 0};
    const int n = TableValueCount(b, spec);
    for (int i = 0; i < n; ++i) values.values.push_back(FloatLiteral(t.values[i]));
    out.push_back(values);
  }
  HeaderConstant image{"// The parameter block byte for byte (little-endian): memcpy into a\n"
                       "// ParameterBlock (controllers/parameter_block.h) and run\n"
                       "// ValidateParameterBlock().",
                       "uint8_t", "kImage", {}, true, 16, 4};
  const auto* p = reinterpret_cast<const uint8_t*>(&b);
  char buf[8];
  for (size_t i = 0; i < sizeof b; ++i) {
    std::snprintf(buf, sizeof buf, "0x%02x", p[i]);
    image.values.push_back(buf);
  }
  out.push_back(image);
  return out;
}

std::string FormatCppConstant(const HeaderConstant& k) {
  std::string s;
  if (!k.comment.empty()) s += k.comment + "\n";
  if (k.align > 0) s += "alignas(" + std::to_string(k.align) + ") ";
  s += "inline constexpr " + k.type + " " + k.name;
  if (!k.array) return s + " = " + k.values.front() + ";\n";
  s += "[" + std::to_string(k.values.size()) + "] = {";
  for (size_t i = 0; i < k.values.size(); ++i) {
    s += (i % static_cast<size_t>(k.per_line) == 0 ? "\n    " : " ") + k.values[i] + ",";
  }
  return s + "\n};\n";
}

std::string FormatCConstant(const HeaderConstant& k, const std::string& attribute) {
  std::string s;
  if (!k.comment.empty()) s += k.comment + "\n";
  if (k.align > 0) s += "ANKLETUNE_PARAMETER_SET_ALIGNED(" + std::to_string(k.align) + ") ";
  // The attribute stands before the name, so that the reader's pattern
  // `name [N] = …` holds for every form.
  s += "static const " + k.type + attribute + " " + k.name;
  if (!k.array) return s + " = " + k.values.front() + ";\n";
  s += "[" + std::to_string(k.values.size()) + "] = {";
  for (size_t i = 0; i < k.values.size(); ++i) {
    s += (i % static_cast<size_t>(k.per_line) == 0 ? "\n    " : " ") + k.values[i] + ",";
  }
  return s + "\n};\n";
}

std::string TextPosition(const std::string& text, size_t byte) {
  size_t line = 1;
  size_t col = 1;
  for (size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

std::optional<FoundConstant> FindHeaderConstant(const std::string& header,
                                                const std::string& name,
                                                const std::string& where) {
  const std::string text = WithoutComments(header);
  std::optional<FoundConstant> found;
  for (size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
    const size_t after = at + name.size();
    if ((at > 0 && IdentifierChar(text[at - 1])) ||
        (after < text.size() && IdentifierChar(text[after]))) {
      continue;
    }
    size_t i = SkipSpace(text, after);
    if (i < text.size() && text[i] == '[') {
      const size_t close = text.find(']', i);
      if (close == std::string::npos) break;
      i = SkipSpace(text, close + 1);
    }
    if (i >= text.size() || text[i] != '=') continue;  // a use, not the definition
    if (found) {
      throw InputError(where + ":" + TextPosition(text, at + 1) + ": " + name +
                       " is defined twice");
    }
    i = SkipSpace(text, i + 1);
    const bool braced = i < text.size() && text[i] == '{';
    const size_t end = text.find(braced ? '}' : ';', i);
    if (end == std::string::npos) {
      throw InputError(where + ":" + TextPosition(text, at + 1) + ": " + name +
                       " is not closed (truncated file?)");
    }
    FoundConstant f;
    f.offset = at;
    std::string token;
    for (size_t k = braced ? i + 1 : i; k <= end; ++k) {
      const char ch = k < end ? text[k] : ',';
      if (ch == ',' || std::isspace(static_cast<unsigned char>(ch))) {
        if (!token.empty()) f.tokens.push_back(token);
        token.clear();
      } else {
        token += ch;
      }
    }
    found = f;
  }
  return found;
}

bool SameLiteral(const std::string& type, const std::string& found, const std::string& expected) {
  const bool is_float = type == "float";
  auto parse = [is_float](std::string s, double* d, unsigned long long* u) {
    const bool hex = s.size() > 1 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
    while (!s.empty()) {
      const char ch = static_cast<char>(std::tolower(static_cast<unsigned char>(s.back())));
      if (ch == 'u' || ch == 'l' || (is_float && !hex && ch == 'f')) {
        s.pop_back();
      } else {
        break;
      }
    }
    if (s.empty()) return false;
    char* end = nullptr;
    errno = 0;
    if (is_float) {
      const float v = std::strtof(s.c_str(), &end);
      *d = static_cast<double>(v);
    } else {
      if (s[0] == '-') return false;
      *u = std::strtoull(s.c_str(), &end, 0);
    }
    return errno == 0 && end == s.c_str() + s.size();
  };
  double df = 0, de = 0;
  unsigned long long uf = 0, ue = 0;
  if (!parse(found, &df, &uf) || !parse(expected, &de, &ue)) return false;
  return is_float ? df == de : uf == ue;
}

void CheckHeaderConstants(const std::string& text, const ParameterSet& set,
                          const std::string& where) {
  const std::string fix = ": the header's constants must agree with its image; export it again "
                          "from the parameter set instead of editing it";
  for (const HeaderConstant& k : HeaderConstants(set)) {
    const std::optional<FoundConstant> f = FindHeaderConstant(text, k.name, where);
    if (!f) throw InputError(where + ": no constant " + k.name + fix);
    const std::string at = where + ":" + TextPosition(text, f->offset + 1) + ": ";
    if (f->tokens.size() != k.values.size()) {
      throw InputError(at + k.name + " has " + std::to_string(f->tokens.size()) +
                       " values, kImage implies " + std::to_string(k.values.size()) + fix);
    }
    for (size_t i = 0; i < k.values.size(); ++i) {
      if (!SameLiteral(k.type, f->tokens[i], k.values[i])) {
        throw InputError(at + k.name + (k.array ? "[" + std::to_string(i) + "]" : "") + " = " +
                         f->tokens[i] + ", but kImage and the firmware range imply " +
                         k.values[i] + fix);
      }
    }
  }
}

}  // namespace ankletune::deploy
