#include "gait/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ankletune_version.h"
#include "datasets/input_error.h"
#include "datasets/units.h"
#include "gait/ranksum.h"
#include "gait/statistics.h"
#include "gait/stride_rule.h"

namespace ankletune::gait {

using datasets::InputError;
using nlohmann::json;

namespace {

constexpr std::array<const char*, 2> kSideNames = {"left", "right"};
constexpr std::array<const char*, 2> kMosKinds = {"ml_mm", "ap_mm"};

std::string Number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  std::string s = buf;
  // "-0.00" reads as a sign that is not there.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

// Window values of one exponent (0: λ_S, 1: λ_L) in one direction; empty if
// that direction failed.
std::vector<double> Windows(const StabilityResult& r, size_t direction, int which) {
  std::vector<double> out;
  const auto& d = r.lyapunov[direction];
  if (!d.result) return out;
  for (const LyapunovResult& w : d.result->windows) out.push_back(which == 0 ? w.lambda_s : w.lambda_l);
  return out;
}

// Cycle margins in mm (kind 0: ML, 1: AP); empty if unavailable.
std::vector<double> Cycles(const StabilityResult& r, size_t side, size_t kind) {
  std::vector<double> out;
  if (!r.mos[side]) return out;
  for (double v : kind == 0 ? r.mos[side]->ml_m : r.mos[side]->ap_m) {
    out.push_back(datasets::units::MToMm(v));
  }
  return out;
}

json Summary(const std::vector<double>& v) {
  if (v.empty()) return {{"mean", nullptr}, {"sd", nullptr}, {"n", 0}};
  const MeanSd m = ComputeMeanSd(v, "comparison");
  return {{"mean", m.mean}, {"sd", m.sd}, {"n", m.n}};
}

// Everything a cell needs, from pooled values of a trial (or a group) and
// of its baseline.
struct Pooled {
  std::array<std::array<std::vector<double>, 2>, 3> lambda;  // [direction][S/L]
  std::array<std::array<std::vector<double>, 2>, 2> mos;     // [side][ML/AP]
  std::array<std::string, 3> lyapunov_error;
  std::string mos_error;
  void Add(const StabilityResult& r) {
    for (size_t d = 0; d < 3; ++d) {
      for (int w = 0; w < 2; ++w) {
        const auto v = Windows(r, d, w);
        lambda[d][static_cast<size_t>(w)].insert(lambda[d][static_cast<size_t>(w)].end(), v.begin(), v.end());
      }
      if (!r.lyapunov[d].result && lyapunov_error[d].empty()) {
        lyapunov_error[d] = !r.lyapunov_error.empty() ? r.lyapunov_error : r.lyapunov[d].error;
      }
    }
    for (size_t s = 0; s < 2; ++s) {
      for (size_t k = 0; k < 2; ++k) {
        const auto v = Cycles(r, s, k);
        mos[s][k].insert(mos[s][k].end(), v.begin(), v.end());
      }
    }
    if (!r.mos[0] && mos_error.empty()) mos_error = !r.com_error.empty() ? r.com_error : r.mos_error;
  }
};

json CompareBlock(const Pooled& x, const Pooled& base, bool is_baseline, const CompareOptions& o) {
  json out;
  for (size_t d = 0; d < 3; ++d) {
    json& j = out["lyapunov"][kDirectionNames[d]];
    if (x.lambda[d][0].empty()) {
      j["error"] = x.lyapunov_error[d].empty() ? "no windows" : x.lyapunov_error[d];
      continue;
    }
    const char* names[2] = {"lambda_s", "lambda_l"};
    const char* deltas[2] = {"delta_lambda_s", "delta_lambda_l"};
    const char* improved[2] = {"improved_s", "improved_l"};
    const char* p_names[2] = {"p_s", "p_l"};
    const char* significant[2] = {"significant_s", "significant_l"};
    for (size_t w = 0; w < 2; ++w) {
      j[names[w]] = Summary(x.lambda[d][w]);
      // The paper's asterisk on λ: the trial's window values against the
      // baseline's, as the margins' cycles are.
      if (is_baseline || base.lambda[d][w].empty()) {
        j[p_names[w]] = nullptr;
        j[significant[w]] = false;
      } else {
        const RankSumResult rs = RankSum(x.lambda[d][w], base.lambda[d][w], o.alpha);
        j[p_names[w]] = rs.p;
        j[significant[w]] = rs.significant;
      }
      if (base.lambda[d][w].empty()) {
        j[deltas[w]] = nullptr;
        j[improved[w]] = nullptr;
        continue;
      }
      const double delta = j[names[w]]["mean"].get<double>() -
                           ComputeMeanSd(base.lambda[d][w], "baseline").mean;
      j[deltas[w]] = delta;
      // Lower exponents: less sensitivity to perturbations (paper's bold).
      j[improved[w]] = !is_baseline && delta < 0.0;
    }
  }
  if (x.mos[0][0].empty() && x.mos[1][0].empty()) {
    out["mos"]["error"] = x.mos_error.empty() ? "no margins" : x.mos_error;
    return out;
  }
  for (size_t s = 0; s < 2; ++s) {
    for (size_t k = 0; k < 2; ++k) {
      json& j = out["mos"][kSideNames[s]][kMosKinds[k]];
      j = Summary(x.mos[s][k]);
      const auto& b = base.mos[s][k];
      if (x.mos[s][k].empty() || b.empty() || is_baseline) {
        j["p"] = nullptr;
        j["significant"] = false;
        j["improved"] = false;
        continue;
      }
      const RankSumResult rs = RankSum(x.mos[s][k], b, o.alpha);
      j["p"] = rs.p;
      j["significant"] = rs.significant;
      // Wider margins: more room before the XcoM leaves the base of support.
      j["improved"] = j["mean"].get<double>() > ComputeMeanSd(b, "baseline").mean;
    }
  }
  return out;
}

const Trial& MatchBaseline(const Trial& t, const std::vector<Trial>& baselines) {
  for (const Trial& b : baselines) {
    if (b.subject == t.subject && b.terrain == t.terrain) return b;
  }
  if (baselines.size() == 1) return baselines.front();
  throw InputError("compare: no baseline for " + t.path + " (subject " + t.subject + ", terrain " +
                   t.terrain + "); give --baseline for each subject and terrain");
}

}  // namespace

std::string TerrainLabel(const datasets::TerrainInfo& terrain) {
  auto one = [](double k) {
    return std::isinf(k) ? std::string("rigid") : Number(datasets::units::NPerMToKnPerM(k), 0);
  };
  const std::string l = one(terrain.k_left_n_per_m), r = one(terrain.k_right_n_per_m);
  if (l == r) return l == "rigid" ? l : l + " kN/m";
  return l + "/" + r + (l == "rigid" || r == "rigid" ? "" : " kN/m");
}

std::string ControllerLabel(const datasets::ControllerInfo& c) {
  switch (c.kind) {
    case datasets::ControllerKind::kTibia:
      return "TC";
    case datasets::ControllerKind::kAdmittance:
      return "AC " + Number(datasets::units::NmPerRadToNmPerDeg(c.k_d_nm_per_rad), 0) + " Nm/deg";
    case datasets::ControllerKind::kNone:
      break;
  }
  return "none";
}

Trial AnalyseTrial(const datasets::Session& session, const std::string& path, const std::string& input_hash,
                   const AnalysisOptions& analysis, const StabilityOptions& stability) {
  const SessionAnalysis a = RunAnalysis(session, analysis);
  Trial t;
  t.path = path;
  t.input_hash = input_hash;
  t.subject = session.meta.subject.id;
  t.terrain = TerrainLabel(session.meta.terrain);
  t.controller = ControllerLabel(session.meta.controller);
  t.stride_rule = analysis.strides;
  t.strides = a.report[static_cast<int>(session.meta.subject.prosthetic_side)];
  t.stability = ComputeStability(a, stability);
  return t;
}

std::map<std::string, SubjectEmbedding> ChooseSubjectEmbeddings(const std::vector<const Trial*>& trials) {
  std::map<std::string, std::array<std::vector<size_t>, 3>> delays, dims;
  std::map<std::string, SubjectEmbedding> out;
  for (const Trial* t : trials) {
    out[t->subject].from_sessions.push_back(t->path);
    for (size_t d = 0; d < 3; ++d) {
      const auto& r = t->stability.lyapunov[d].result;
      if (!r || r->windows.empty()) continue;
      delays[t->subject][d].push_back(r->windows.front().delay);
      dims[t->subject][d].push_back(r->windows.front().dim);
    }
  }
  auto upper_median = [](std::vector<size_t> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  for (auto& [subject, e] : out) {
    for (size_t d = 0; d < 3; ++d) {
      if (delays[subject][d].empty()) {
        throw InputError("compare: subject " + subject + ": no trial has Lyapunov exponents in " +
                         kDirectionNames[d] + ", so no embedding can be fixed for the subject");
      }
      e.delay[d] = upper_median(delays[subject][d]);
      e.dim[d] = upper_median(dims[subject][d]);
    }
  }
  return out;
}

StabilityOptions WithEmbedding(const StabilityOptions& base, const SubjectEmbedding& e) {
  StabilityOptions o = base;
  for (size_t d = 0; d < 3; ++d) {
    o.delay_per_direction[d] = e.delay[d];
    o.dim_per_direction[d] = e.dim[d];
  }
  return o;
}

bool CompareOptions::IsValid(std::string* error) const {
  if (!(alpha > 0.0 && alpha < 1.0)) {
    if (error) *error = "alpha " + std::to_string(alpha) + " outside (0, 1)";
    return false;
  }
  return true;
}

json CompareTrials(const std::vector<Trial>& trials, const std::vector<Trial>& baselines,
                   const CompareOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("compare: " + error);
  if (baselines.empty()) throw InputError("compare: no baseline session");
  json out;
  out["tool_version"] = ANKLETUNE_VERSION;
  out["alpha"] = options.alpha;
  // One stride rule for every trial (gait/stride_rule.h), stated once.
  for (const Trial& t : trials) {
    if (StrideRuleText(t.stride_rule) != StrideRuleText(baselines.front().stride_rule)) {
      throw InputError("compare: " + t.path + " was analysed with the stride rule '" + StrideRuleText(t.stride_rule) +
                       "', the baseline " + baselines.front().path + " with '" +
                       StrideRuleText(baselines.front().stride_rule) + "'");
    }
  }
  out["stride_rule"] = StrideRuleJson(baselines.front().stride_rule);
  {
    json& e = out["embedding"];
    e["choice"] = options.subject_embeddings.empty() ? "per_trial" : "per_subject";
    e["note"] = options.subject_embeddings.empty()
                    ? "each trial chose its own delay (first AMI minimum) and dimension (FNN) per direction"
                    : "per subject and direction, the median of its trials' own delays and dimensions, fixed for "
                      "all of the subject's trials (baselines included)";
    for (const auto& [subject, se] : options.subject_embeddings) {
      for (size_t d = 0; d < 3; ++d) {
        e["subjects"][subject][kDirectionNames[d]] = {{"delay", se.delay[d]}, {"dim", se.dim[d]}};
      }
      e["subjects"][subject]["from_sessions"] = se.from_sessions;
    }
  }
  out["baselines"] = json::array();
  for (const Trial& b : baselines) {
    out["baselines"].push_back({{"session", b.path}, {"subject", b.subject}, {"terrain", b.terrain},
                                {"controller", b.controller}, {"fnv1a64", b.input_hash}});
  }
  // Baselines appear as rows too (Δ = 0), first in their terrain.
  std::vector<std::pair<const Trial*, const Trial*>> rows;
  for (const Trial& b : baselines) rows.emplace_back(&b, &b);
  for (const Trial& t : trials) rows.emplace_back(&t, &MatchBaseline(t, baselines));

  out["trials"] = json::array();
  // Groups for the averages: (terrain, controller) → trials and baselines.
  std::vector<std::pair<std::string, std::string>> group_order;
  std::map<std::pair<std::string, std::string>, std::pair<Pooled, Pooled>> groups;
  std::map<std::pair<std::string, std::string>, std::set<const Trial*>> group_baselines;
  std::map<std::pair<std::string, std::string>, std::set<std::string>> group_subjects;
  for (const auto& [t, b] : rows) {
    Pooled x, base;
    x.Add(t->stability);
    base.Add(b->stability);
    const bool is_baseline = t == b;
    json j = CompareBlock(x, base, is_baseline, options);
    j["session"] = t->path;
    j["fnv1a64"] = t->input_hash;
    j["subject"] = t->subject;
    j["terrain"] = t->terrain;
    j["controller"] = t->controller;
    j["baseline"] = b->path;
    j["is_baseline"] = is_baseline;
    j["strides"] = {{"detected", t->strides.total}, {"dropped_first", t->strides.dropped_first},
                    {"kept", t->strides.kept}};
    for (size_t d = 0; d < 3; ++d) {
      const auto& r = t->stability.lyapunov[d].result;
      if (r && !r->windows.empty() && j["lyapunov"][kDirectionNames[d]].is_object()) {
        j["lyapunov"][kDirectionNames[d]]["delay"] = r->windows.front().delay;
        j["lyapunov"][kDirectionNames[d]]["dim"] = r->windows.front().dim;
      }
    }
    out["trials"].push_back(j);

    const auto key = std::make_pair(t->terrain, t->controller);
    if (!groups.count(key)) group_order.push_back(key);
    auto& g = groups[key];
    g.first.Add(t->stability);
    if (group_baselines[key].insert(b).second) g.second.Add(b->stability);
    group_subjects[key].insert(t->subject);
  }
  out["averages"] = json::array();
  for (const auto& key : group_order) {
    const auto& g = groups[key];
    const bool is_baseline = std::all_of(
        rows.begin(), rows.end(), [&](const auto& r) {
          return !(r.first->terrain == key.first && r.first->controller == key.second) ||
                 r.first == r.second;
        });
    json j = CompareBlock(g.first, g.second, is_baseline, options);
    j["terrain"] = key.first;
    j["controller"] = key.second;
    j["n_subjects"] = group_subjects[key].size();
    j["is_baseline"] = is_baseline;
    out["averages"].push_back(j);
  }
  return out;
}

namespace {

std::string Cell(const json& summary, bool bold, bool star, int digits) {
  if (!summary.is_object() || !summary.contains("mean") || summary["mean"].is_null()) return "–";
  std::string s = Number(summary["mean"].get<double>(), digits) + " ± " +
                  Number(summary["sd"].get<double>(), digits);
  if (bold) s = "**" + s + "**";
  if (star) s += " (*)";
  return s;
}

bool Flag(const json& j, const char* key) { return j.contains(key) && j[key].is_boolean() && j[key].get<bool>(); }

const json* Find(const json& list, const std::string& terrain, const std::string& controller,
                 const std::string* subject) {
  for (const json& j : list) {
    if (j["terrain"] == terrain && j["controller"] == controller &&
        (subject == nullptr || j["subject"] == *subject)) {
      return &j;
    }
  }
  return nullptr;
}

}  // namespace

std::string CompareCsv(const json& c) {
  std::ostringstream s;
  s << "terrain,controller,subject,session,is_baseline";
  for (const char* d : kDirectionNames) {
    for (const char* f : {"lambda_s", "lambda_l"}) s << "," << d << "_" << f << "_mean," << d << "_" << f << "_sd";
    s << "," << d << "_delta_lambda_s," << d << "_delta_lambda_l";
    s << "," << d << "_p_s," << d << "_p_l," << d << "_significant_s," << d << "_significant_l";
  }
  for (const char* side : kSideNames) {
    for (const char* k : kMosKinds) {
      s << "," << side << "_" << k << "_mean," << side << "_" << k << "_sd," << side << "_" << k
        << "_p," << side << "_" << k << "_significant";
    }
  }
  s << ",strides_detected,strides_dropped_first,strides_kept,stride_rule\n";
  const std::string rule = c.contains("stride_rule") ? "\"" + c["stride_rule"]["text"].get<std::string>() + "\"" : "";
  auto num = [](const json& j) {
    return j.is_number() ? Number(j.get<double>(), 6) : std::string();
  };
  auto row = [&](const json& j, const std::string& subject, const std::string& session) {
    s << j["terrain"].get<std::string>() << "," << j["controller"].get<std::string>() << ","
      << subject << "," << session << "," << (Flag(j, "is_baseline") ? 1 : 0);
    for (const char* d : kDirectionNames) {
      const json& l = j["lyapunov"][d];
      for (const char* f : {"lambda_s", "lambda_l"}) {
        s << "," << (l.contains(f) ? num(l[f]["mean"]) : "") << "," << (l.contains(f) ? num(l[f]["sd"]) : "");
      }
      s << "," << (l.contains("delta_lambda_s") ? num(l["delta_lambda_s"]) : "") << ","
        << (l.contains("delta_lambda_l") ? num(l["delta_lambda_l"]) : "");
      s << "," << (l.contains("p_s") ? num(l["p_s"]) : "") << ","
        << (l.contains("p_l") ? num(l["p_l"]) : "") << "," << (Flag(l, "significant_s") ? 1 : 0)
        << "," << (Flag(l, "significant_l") ? 1 : 0);
    }
    for (const char* side : kSideNames) {
      for (const char* k : kMosKinds) {
        const bool has = j["mos"].contains(side);
        const json m = has ? j["mos"][side][k] : json::object();
        s << "," << (has ? num(m["mean"]) : "") << "," << (has ? num(m["sd"]) : "") << ","
          << (has ? num(m["p"]) : "") << "," << (has && Flag(m, "significant") ? 1 : 0);
      }
    }
    const json st = j.contains("strides") ? j["strides"] : json::object();
    auto count = [&](const char* k) { return st.contains(k) ? std::to_string(st[k].get<size_t>()) : std::string(); };
    s << "," << count("detected") << "," << count("dropped_first") << "," << count("kept") << "," << rule << "\n";
  };
  for (const json& j : c["trials"]) row(j, j["subject"].get<std::string>(), j["session"].get<std::string>());
  for (const json& j : c["averages"]) row(j, "average", "");
  return s.str();
}

std::string CompareMarkdown(const json& c) {
  std::vector<std::string> terrains, subjects;
  std::map<std::string, std::vector<std::string>> controllers;  // per terrain, baseline first
  for (const json& j : c["trials"]) {
    const std::string t = j["terrain"], ctl = j["controller"], subj = j["subject"];
    if (std::find(terrains.begin(), terrains.end(), t) == terrains.end()) terrains.push_back(t);
    if (std::find(subjects.begin(), subjects.end(), subj) == subjects.end()) subjects.push_back(subj);
    auto& list = controllers[t];
    if (std::find(list.begin(), list.end(), ctl) == list.end()) list.push_back(ctl);
  }
  std::ostringstream s;
  s << "# Controller comparison\n\n"
    << "Mean ± SD (λ over windows, MOS over cycles). **Bold**: improved against the baseline "
       "(lower λ, higher MOS). (*): rank-sum p < "
    << Number(c["alpha"].get<double>(), 3) << " against the baseline. Average: all subjects pooled.\n";
  if (c.contains("stride_rule")) s << "\nStrides: " << c["stride_rule"]["text"].get<std::string>() << ".\n";
  if (c.contains("embedding")) s << "Embedding: " << c["embedding"]["note"].get<std::string>() << ".\n";
  for (const std::string& terrain : terrains) {
    const auto& ctls = controllers[terrain];
    for (const char* which : {"lambda_s", "lambda_l"}) {
      const bool is_s = std::string(which) == "lambda_s";
      s << "\n## Maximum Lyapunov exponents, " << terrain << ": " << (is_s ? "λ_S" : "λ_L")
        << " (1/stride)\n\n| Controller";
      for (const char* d : kDirectionNames) {
        for (const auto& subj : subjects) s << " | " << d << " " << subj;
        s << " | " << d << " average";
      }
      s << " |\n|---";
      for (size_t i = 0; i < 3 * (subjects.size() + 1); ++i) s << "|---";
      s << "|\n";
      for (const auto& ctl : ctls) {
        s << "| " << ctl;
        for (const char* d : kDirectionNames) {
          auto cell = [&](const json* j) {
            if (j == nullptr || !j->at("lyapunov").contains(d)) return std::string("–");
            const json& l = j->at("lyapunov")[d];
            return Cell(l.contains(which) ? l[which] : json(), Flag(l, is_s ? "improved_s" : "improved_l"),
                        Flag(l, is_s ? "significant_s" : "significant_l"), 2);
          };
          for (const auto& subj : subjects) s << " | " << cell(Find(c["trials"], terrain, ctl, &subj));
          s << " | " << cell(Find(c["averages"], terrain, ctl, nullptr));
        }
        s << " |\n";
      }
    }
    for (size_t k = 0; k < 2; ++k) {
      s << "\n## Margins of stability, " << terrain << ": " << (k == 0 ? "MOS_ML" : "MOS_AP")
        << " (mm)\n\n| Controller";
      for (const char* side : kSideNames) {
        for (const auto& subj : subjects) s << " | " << side << " " << subj;
        s << " | " << side << " average";
      }
      s << " |\n|---";
      for (size_t i = 0; i < 2 * (subjects.size() + 1); ++i) s << "|---";
      s << "|\n";
      for (const auto& ctl : ctls) {
        s << "| " << ctl;
        for (const char* side : kSideNames) {
          auto cell = [&](const json* j) {
            if (j == nullptr || !j->at("mos").contains(side)) return std::string("–");
            const json& m = j->at("mos")[side][kMosKinds[k]];
            return Cell(m, Flag(m, "improved"), Flag(m, "significant"), 2);
          };
          for (const auto& subj : subjects) s << " | " << cell(Find(c["trials"], terrain, ctl, &subj));
          s << " | " << cell(Find(c["averages"], terrain, ctl, nullptr));
        }
        s << " |\n";
      }
    }
  }
  return s.str();
}

}  // namespace ankletune::gait
