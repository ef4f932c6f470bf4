// Controller comparison tables: the paper's Results tables from analysed
// trials (Tables "Maximum Lyapunov Exponents …" and "Margins of Stability …").
//
// For each trial (subject × terrain × controller) against its baseline (the
// tibia controller on the same terrain and subject):
//   λ_S, λ_L per direction: mean ± SD over windows, Δλ = λ − λ_TC, "improved"
//     when Δλ < 0 (the paper's bold), the two-sided rank-sum p of the
//     trial's window values against the baseline's (p_s, p_l; null for the
//     baseline itself), "significant" when p < α (the paper's asterisk);
//   MOS_ML, MOS_AP per side: mean ± SD over cycles, the two-sided rank-sum p
//     against the baseline's cycles (gait/ranksum.h), "significant" when
//     p < α (the paper's asterisk), "improved" when the mean is higher.
// Averages across subjects pool what the per-subject cells summarise (all
// windows, all cycles), which is how the paper's "Average" columns read
// (e.g. λ_S TC 7.84 ± 0.57 from 7.13/8.46/7.93 ± ~0.1), with the rank-sum
// of pooled cycles against the pooled baselines.
// Baseline matching: same subject and terrain; failing that the only
// baseline given; otherwise an InputError names the trial.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "datasets/session.h"
#include "gait/analysis.h"
#include "gait/stability.h"

namespace ankletune::gait {

struct Trial {
  std::string path;          // session directory, for the report
  std::string input_hash;    // e.g. FNV-1a of session.toml + data files
  std::string subject;
  std::string terrain;       // "rigid" or "63 kN/m" (equal belts) or "63/25 kN/m"
  std::string controller;    // "TC" or "AC 10 Nm/deg"
  StabilityResult stability;
  StrideOptions stride_rule = DefaultStrideRule();  // as applied (gait/stride_rule.h)
  StrideReport strides;                             // prosthetic side
};

// One session analysed as `ankletune compare` does: gait/analysis.h with
// `analysis` (the shared stride rule by default), then gait/stability.h.
Trial AnalyseTrial(const datasets::Session& session, const std::string& path, const std::string& input_hash,
                   const AnalysisOptions& analysis, const StabilityOptions& stability);

// One embedding (τ, d per direction ml/ap/vt) for every trial of a subject,
// baselines included: comparing λ across trials is only meaningful in one
// state space (the usual practice when trials are compared). Per direction
// the median of the trials' own τ and of their own d (upper median for an
// even count), from trials analysed with their own choice.
struct SubjectEmbedding {
  std::array<size_t, 3> delay{}, dim{};
  std::vector<std::string> from_sessions;
};
// Throws InputError naming the subject when none of its trials has a
// Lyapunov result in some direction.
std::map<std::string, SubjectEmbedding> ChooseSubjectEmbeddings(const std::vector<const Trial*>& trials);

// `base` with the subject's τ and d fixed per direction.
StabilityOptions WithEmbedding(const StabilityOptions& base, const SubjectEmbedding& e);

// Labels from the session's metadata.
std::string TerrainLabel(const datasets::TerrainInfo& terrain);
std::string ControllerLabel(const datasets::ControllerInfo& controller);

struct CompareOptions {
  double alpha = 0.01;
  // Recorded in comparison.json `embedding`: empty = each trial chose its
  // own τ and d; else the per-subject choice every trial was analysed with.
  std::map<std::string, SubjectEmbedding> subject_embeddings;
  bool IsValid(std::string* error) const;
};

// The comparison as JSON (layout in gait/README.md). Throws
// datasets::InputError when a trial has no matching baseline.
nlohmann::json CompareTrials(const std::vector<Trial>& trials, const std::vector<Trial>& baselines,
                             const CompareOptions& options = {});

// One row per trial and per average: the flat table for spreadsheets.
std::string CompareCsv(const nlohmann::json& comparison);

// The paper's tables, one set per terrain: λ_S and λ_L (directions ×
// subjects + average), MOS_ML and MOS_AP (sides × subjects + average);
// **bold** = improved, (*) = significant.
std::string CompareMarkdown(const nlohmann::json& comparison);

}  // namespace ankletune::gait
