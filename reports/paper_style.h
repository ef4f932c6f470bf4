// The paper's figure conventions (Results, figures "Stability measures for
// walking trials over … compliant terrain"): blue and orange for the tibia
// controller on rigid and on compliant terrain, yellow, purple and green for
// the admittance controller at K_d = 10, 15 and 20 N·m/deg; circles,
// diamonds and squares for the first, second and third subject. Controllers
// outside those five take the next colours of one fixed list, in the order
// of their labels, so one controller has one colour across every figure.
#pragma once

#include <string>
#include <vector>

namespace ankletune::reports {

// "TC rigid", "TC compliant", "AC 10 Nm/deg", ... : the key a colour hangs on.
// `terrain` is a gait::TerrainLabel ("rigid", "63 kN/m", "63/25 kN/m").
std::string ControllerKey(const std::string& controller, const std::string& terrain);

// The colour of a key; `all` (every key of the report) orders the keys that
// are not one of the paper's five.
std::string PaperColour(const std::string& key, const std::vector<std::string>& all);

// gnuplot point type of the i-th subject (0: circle, 1: diamond, 2: square,
// then triangles), and its name for captions.
int SubjectPointType(size_t i);
const char* SubjectMarkerName(size_t i);

// Paper order of keys: TC rigid, TC compliant, AC by K_d, others by label.
bool KeyBefore(const std::string& a, const std::string& b);

// Text drawn as written in gnuplot's enhanced mode (no subscripts from "_").
std::string Literal(const std::string& text);

}  // namespace ankletune::reports
