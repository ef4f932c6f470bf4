// The one stride rule of every command that analyses a session (`analyze`,
// `compare`, `tune` on simulated or logged gait) and that `report` states:
// of n strides detected on a side, the first min(25, max(n − 175, 0)) are
// dropped as the start-up transient and the next 175 usable ones are kept
// (gait/cycles.h StrideOptions with drop_first_auto). The paper drops 25 of
// 200 to keep 175; a 199-stride trial loses 24 and still keeps 175, a
// 60-stride trial loses none. Every output writes the rule it applied
// (StrideRuleJson) next to what it dropped, so two commands' numbers for
// the same session can be checked against each other.
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "gait/cycles.h"

namespace ankletune::gait {

inline constexpr size_t kRuleDropFirst = 25;
inline constexpr size_t kRuleKeep = 175;

// The shared rule: drop_first 25 (auto), keep 175; other StrideOptions at
// their defaults.
StrideOptions DefaultStrideRule();

// "first min(25, n − 175) of n detected strides dropped as transients, next
// 175 kept" (auto) or "first 25 strides dropped, next 175 kept" (fixed).
std::string StrideRuleText(const StrideOptions& rule);

// {"drop_first": 25, "drop_first_auto": true, "keep": 175, "text": "..."}.
nlohmann::json StrideRuleJson(const StrideOptions& rule);

// The command-line form: `drop_first` is "auto" or a whole number N (exactly
// N dropped); `flag` names the option in the InputError for anything else.
StrideOptions ParseStrideRule(const std::string& drop_first, size_t keep, const char* flag = "--drop-first");

}  // namespace ankletune::gait
