// `inspect` and `diff` text: fields with file units, tables with the
// largest change and its grid node, provenance differences.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "controllers/parameter_block.h"
#include "deploy/export_options.h"
#include "deploy/parameter_fields.h"
#include "deploy/parameter_report.h"
#include "deploy/parameter_set.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;

bool Contains(const std::vector<std::string>& lines, const std::string& s) {
  for (const std::string& l : lines) {
    if (l == s) return true;
  }
  return false;
}

TEST(ParameterReport, DiffListsChangedFieldsWithUnits) {
  ParameterSet a;
  ExportOverrides o;
  o.k_d_nm_per_deg = 12.0;
  o.subject = "S01";
  ApplyOverrides(&a, o);
  ParameterSet b = a;
  ExportOverrides o2;
  o2.k_d_nm_per_deg = 18.0;
  o2.b_d_nms_per_deg = 0.25;
  o2.generation = 4;
  o2.terrain = "compliant 25 kN/m";
  ApplyOverrides(&b, o2);
  // One LUT1 node raised by 0.5 N·m, at ix = 2, iy = 3.
  c::At(b.block.lut1, 2, 3) += 0.5f;
  c::SealParameterBlock(&b.block);
  const std::vector<std::string> d = DiffParameterSets(a, b);
  EXPECT_TRUE(Contains(d, "admittance.k_d_nm_per_deg: 12 -> 18 N·m/deg")) << ::testing::PrintToString(d);
  EXPECT_TRUE(Contains(d, "admittance.b_d_nms_per_deg: 0 -> 0.25 N·m·s/deg"));
  EXPECT_TRUE(Contains(d, "generation: 0 -> 4"));
  EXPECT_TRUE(Contains(d, "provenance.terrain:  -> compliant 25 kN/m"));
  bool lut = false;
  for (const std::string& l : d) {
    if (l.rfind("lut1.moment_nm: 1 of ", 0) == 0) {
      lut = true;
      EXPECT_NE(l.find("largest |change| 0.5 N·m"), std::string::npos) << l;
      const double x_mm = static_cast<double>(c::AxisNode(a.block.lut1.x, 2)) * 1e3;
      EXPECT_NE(l.find("motor_position_mm = " + FormatNumber(x_mm)), std::string::npos) << l;
    }
  }
  EXPECT_TRUE(lut) << ::testing::PrintToString(d);
  EXPECT_TRUE(DiffParameterSets(a, a).empty());
}

TEST(ParameterReport, InspectShowsUnitsProvenanceAndVerdict) {
  ParameterSet set;
  ExportOverrides o;
  o.k_d_nm_per_deg = 20.0;
  o.device_serial = "ROA-0001";
  ApplyOverrides(&set, o);
  set.provenance.sources.push_back({"lut_fit", "lut.json", "fnv1a64:00"});
  const std::string text = DescribeParameterSet(set, "x.json", ParameterFormat::kJson);
  EXPECT_NE(text.find("  k_d_nm_per_deg = 20 N·m/deg\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  leg_length_mm = 900 mm\n"), std::string::npos) << text;
  EXPECT_NE(text.find("device validator: valid"), std::string::npos);
  EXPECT_NE(text.find("source lut_fit: lut.json (fnv1a64:00)"), std::string::npos);
  EXPECT_NE(text.find("lut3: motor_position_mm = f(ankle_angle_deg "), std::string::npos) << text;
  set.block.admittance.k_d_nm_per_rad = 1.0f;  // unsealed and out of range
  EXPECT_NE(DescribeParameterSet(set, "x.bin", ParameterFormat::kBinary).find("bad_crc"),
            std::string::npos);
}

}  // namespace
}  // namespace ankletune::deploy
