// What a result directory holds, detected from the files the commands write:
// analysis.json (`analyze`), comparison.json (`compare`), lut.json and
// fit_report.json (`fit-lut`), result.json (`tune`).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ankletune::reports {

enum class ResultKind { kAnalysis, kComparison, kLut, kTuning };

const char* ResultKindName(ResultKind kind);

struct ResultDir {
  std::filesystem::path path;
  std::vector<ResultKind> kinds;
  nlohmann::json analysis, comparison, lut, fit_report, tuning;  // null when absent
  bool Has(ResultKind k) const;
  // How captions and tables name this input: the directory's name, or its
  // parent's when it is a stage's generic "out" (`ankletune run` writes
  // DIR/tune/out, DIR/compare/out: "tune", "compare").
  std::string Label() const;
};

// Throws datasets::InputError if `dir` is not a readable directory, holds
// none of the known files, or a known file is not valid JSON (naming the
// file, line and column).
ResultDir DetectResults(const std::filesystem::path& dir);

}  // namespace ankletune::reports
