// Quasi-stiffness over controlled dorsiflexion (the human ankle's second
// rocker) of sessions with an ankle log: from the plantarflexion peak of
// loading response (within the first 30 % of stance) to the dorsiflexion
// peak before toe-off, the least-squares slope of moment on angle, per
// stance; analysis.json `controlled_dorsiflexion` (fields in gait/analysis.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "gait/pipeline.h"

namespace ankletune::gait {

// `stances`: [strike_s, toe_off_s] per stance of `side`; `basis` says which.
nlohmann::json ControlledDorsiflexionJson(const PreprocessedSession& pre,
                                          const std::vector<std::pair<double, double>>& stances,
                                          const std::string& basis, int side);

}  // namespace ankletune::gait
