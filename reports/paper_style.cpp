#include "reports/paper_style.h"

#include <algorithm>
#include <cstdlib>

namespace ankletune::reports {

namespace {

// MATLAB's default line colours, which the paper's figures use.
constexpr const char* kTcRigid = "#0072bd";
constexpr const char* kTcCompliant = "#d95319";
constexpr const char* kAc10 = "#edb120";
constexpr const char* kAc15 = "#7e2f8e";
constexpr const char* kAc20 = "#77ac30";
constexpr const char* kOthers[] = {"#4dbeee", "#a2142f", "#000000", "#808080", "#e377c2", "#17becf"};

// K_d of an "AC 15 Nm/deg" label, or -1.
double AcStiffness(const std::string& key) {
  if (key.rfind("AC ", 0) != 0) return -1.0;
  return std::atof(key.c_str() + 3);
}

int Rank(const std::string& key) {
  if (key == "TC rigid") return 0;
  if (key == "TC compliant") return 1;
  if (AcStiffness(key) > 0.0) return 2;
  return 3;
}

}  // namespace

std::string ControllerKey(const std::string& controller, const std::string& terrain) {
  if (controller == "TC") return terrain == "rigid" ? "TC rigid" : "TC compliant";
  return controller;
}

bool KeyBefore(const std::string& a, const std::string& b) {
  const int ra = Rank(a), rb = Rank(b);
  if (ra != rb) return ra < rb;
  if (ra == 2 && AcStiffness(a) != AcStiffness(b)) return AcStiffness(a) < AcStiffness(b);
  return a < b;
}

std::string PaperColour(const std::string& key, const std::vector<std::string>& all) {
  if (key == "TC rigid") return kTcRigid;
  if (key == "TC compliant") return kTcCompliant;
  const double k = AcStiffness(key);
  if (k == 10.0) return kAc10;
  if (k == 15.0) return kAc15;
  if (k == 20.0) return kAc20;
  std::vector<std::string> others;
  for (const std::string& a : all) {
    if (a == "TC rigid" || a == "TC compliant") continue;
    const double ka = AcStiffness(a);
    if (ka == 10.0 || ka == 15.0 || ka == 20.0) continue;
    others.push_back(a);
  }
  std::sort(others.begin(), others.end(), KeyBefore);
  others.erase(std::unique(others.begin(), others.end()), others.end());
  const auto it = std::find(others.begin(), others.end(), key);
  const size_t i = it == others.end() ? 0 : static_cast<size_t>(it - others.begin());
  return kOthers[i % (sizeof(kOthers) / sizeof(kOthers[0]))];
}

int SubjectPointType(size_t i) {
  static const int kTypes[] = {7, 13, 5, 9, 11};
  return kTypes[i % 5];
}

const char* SubjectMarkerName(size_t i) {
  static const char* kNames[] = {"circle", "diamond", "square", "triangle", "inverted triangle"};
  return kNames[i % 5];
}

std::string Literal(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace ankletune::reports
