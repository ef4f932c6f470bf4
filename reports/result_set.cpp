#include "reports/result_set.h"

#include <algorithm>
#include <system_error>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "datasets/json_text.h"

namespace ankletune::reports {

const char* ResultKindName(ResultKind kind) {
  switch (kind) {
    case ResultKind::kAnalysis: return "analysis";
    case ResultKind::kComparison: return "comparison";
    case ResultKind::kLut: return "lut";
    case ResultKind::kTuning: return "tuning";
  }
  return "?";
}

bool ResultDir::Has(ResultKind k) const { return std::find(kinds.begin(), kinds.end(), k) != kinds.end(); }

namespace {

nlohmann::json Load(const std::filesystem::path& file) {
  return datasets::ParseJsonText(datasets::ReadFile(file), file.string());
}

}  // namespace

std::string ResultDir::Label() const {
  const std::filesystem::path p = path.filename().empty() ? path.parent_path() : path;
  const std::string name = p.filename().string();
  if (name == "out" && !p.parent_path().filename().empty()) return p.parent_path().filename().string();
  return name;
}

ResultDir DetectResults(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw datasets::InputError(dir.string() + ": not a readable result directory");
  }
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) throw datasets::InputError(dir.string() + ": cannot read directory (" + ec.message() + ")");
  ResultDir r;
  r.path = dir;
  auto has = [&](const char* f) { return std::filesystem::is_regular_file(dir / f, ec); };
  if (has("analysis.json")) {
    r.analysis = Load(dir / "analysis.json");
    r.kinds.push_back(ResultKind::kAnalysis);
  }
  if (has("comparison.json")) {
    r.comparison = Load(dir / "comparison.json");
    if (!r.comparison.contains("trials")) {
      throw datasets::InputError((dir / "comparison.json").string() + ": field 'trials' missing (expected a comparison from `ankletune compare`)");
    }
    r.kinds.push_back(ResultKind::kComparison);
  }
  if (has("lut.json")) {
    r.lut = Load(dir / "lut.json");
    if (has("fit_report.json")) r.fit_report = Load(dir / "fit_report.json");
    r.kinds.push_back(ResultKind::kLut);
  }
  if (has("result.json")) {
    r.tuning = Load(dir / "result.json");
    if (!r.tuning.contains("runs")) {
      throw datasets::InputError((dir / "result.json").string() + ": field 'runs' missing (expected a result from `ankletune tune`)");
    }
    r.kinds.push_back(ResultKind::kTuning);
  }
  if (r.kinds.empty()) {
    throw datasets::InputError(dir.string() + ": holds none of analysis.json, comparison.json, lut.json, result.json");
  }
  return r;
}

}  // namespace ankletune::reports
