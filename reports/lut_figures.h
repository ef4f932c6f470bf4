// The LUT figures of a fit-lut result (lut.json, fit_report.json; ident/lut.h,
// ident/fit_report_inversion.h): LUT1 surface, residual (node standard
// error) and coverage maps, the cross-validation curve and the LUT3
// inversion error map. Surfaces and maps are gnuplot pm3d plots written
// directly (no Plot model: they are grids, not series).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "reports/gnuplot.h"
#include "reports/result_set.h"

namespace ankletune::reports {

// `Name(stem)` gives each figure's file stem; skipped figures add a note.
std::vector<Figure> LutFigures(const ResultDir& r, const std::function<std::string(const std::string&)>& Name,
                               std::vector<std::string>* notes);

}  // namespace ankletune::reports
