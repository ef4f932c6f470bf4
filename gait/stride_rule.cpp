#include "gait/stride_rule.h"

#include <exception>

#include <nlohmann/json.hpp>

#include "datasets/input_error.h"

namespace ankletune::gait {

StrideOptions DefaultStrideRule() {
  StrideOptions o;
  o.drop_first = kRuleDropFirst;
  o.keep = kRuleKeep;
  o.drop_first_auto = true;
  return o;
}

std::string StrideRuleText(const StrideOptions& r) {
  const std::string d = std::to_string(r.drop_first), k = std::to_string(r.keep);
  if (r.drop_first_auto) {
    return "first min(" + d + ", n - " + k + ") of n detected strides dropped as transients (none when n <= " + k +
           "), next " + k + " usable strides kept";
  }
  return "first " + d + " detected strides dropped as transients, next " + k + " usable strides kept";
}

nlohmann::json StrideRuleJson(const StrideOptions& r) {
  return {{"drop_first", r.drop_first}, {"drop_first_auto", r.drop_first_auto}, {"keep", r.keep},
          {"text", StrideRuleText(r)}};
}

StrideOptions ParseStrideRule(const std::string& drop_first, size_t keep, const char* flag) {
  StrideOptions o = DefaultStrideRule();
  o.keep = keep;
  if (drop_first == "auto") return o;
  size_t used = 0;
  unsigned long long n = 0;
  try {
    n = std::stoull(drop_first, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != drop_first.size() || drop_first[0] == '-') {
    throw datasets::InputError(std::string(flag) + ": '" + drop_first + "' is neither 'auto' nor a whole number of strides");
  }
  o.drop_first = static_cast<size_t>(n);
  o.drop_first_auto = false;
  return o;
}

}  // namespace ankletune::gait
