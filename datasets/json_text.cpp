#include "datasets/json_text.h"

#include <cstdlib>

#include "datasets/input_error.h"
#include "datasets/number_rule.h"

namespace ankletune::datasets {
namespace {

using Json = nlohmann::json;

// The DOM builder nlohmann's json::parse uses, remembering the last key and
// where an error happened. sax_parse is a template on the handler type, so
// these members are the ones it calls.
class PlaceTrackingParser : public nlohmann::detail::json_sax_dom_parser<Json> {
 public:
  explicit PlaceTrackingParser(Json& target)
      : nlohmann::detail::json_sax_dom_parser<Json>(target, /*allow_exceptions_=*/false) {}

  bool key(std::string& k) {
    last_key = k;
    return nlohmann::detail::json_sax_dom_parser<Json>::key(k);
  }
  bool parse_error(std::size_t position, const std::string& token,
                   const nlohmann::detail::exception& e) {
    failed = true;
    error_position = position;
    error_token = token;
    error_id = e.id;
    error_what = e.what();
    return false;
  }

  std::string last_key;
  bool failed = false;
  std::size_t error_position = 0;
  std::string error_token;
  int error_id = 0;
  std::string error_what;
};

}  // namespace

std::string LineColumn(const std::string& text, size_t byte) {
  size_t line = 1;
  size_t col = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

Json ParseJsonText(const std::string& text, const std::string& name) {
  Json root;
  PlaceTrackingParser sax(root);
  Json::sax_parse(text, &sax);
  if (!sax.failed) return root;
  // The position is just past the offending character; an overflowing
  // number is named from its first digit.
  const size_t back = sax.error_id == 406 ? sax.error_token.size() : 1;
  const size_t start = sax.error_position >= back ? sax.error_position - back : 0;
  const std::string where = name + ":" + LineColumn(text, start);
  if (sax.error_id == 406) {
    const double v = std::strtod(sax.error_token.c_str(), nullptr);
    RequireNumber(v, sax.error_token, where,
                  sax.last_key.empty() ? std::string("value") : "key '" + sax.last_key + "'",
                  PlausibleRangeOf(sax.last_key));
  }
  throw InputError(where + ": not valid JSON (" + sax.error_what + ")");
}

}  // namespace ankletune::datasets
