// The one table of the parameter block's fields as files show them: name,
// file unit and the datasets/units.h conversion between the block's SI
// float and the file value. The JSON reader/writer, `inspect` and `diff`
// all walk this table, so a field has one name and one unit everywhere.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "controllers/parameter_block.h"

namespace ankletune::deploy {

using UnitConversion = double (*)(double);

struct ScalarField {
  const char* group;  // "admittance", "tibia", "limits"
  const char* key;    // file name with unit suffix, e.g. "k_d_nm_per_deg"
  const char* unit;   // for people, e.g. "N·m/deg"
  size_t offset;      // of the float inside ParameterBlock
  UnitConversion to_file;
  UnitConversion from_file;
};

struct AxisSpec {
  const char* quantity;  // e.g. "motor_position_mm"
  const char* unit;
  UnitConversion to_file;
  UnitConversion from_file;
};

struct TableSpec {
  const char* name;        // "lut1", "lut2", "lut3", "gait_lut"
  const char* values_key;  // e.g. "moment_nm"
  const char* values_unit;
  UnitConversion values_to_file;
  UnitConversion values_from_file;
  AxisSpec x;
  AxisSpec y;       // unused for a 1-D table
  bool two_d;
};

const std::vector<ScalarField>& ScalarFields();
const std::vector<TableSpec>& TableSpecs();

float GetScalar(const controllers::ParameterBlock& block, const ScalarField& field);
void SetScalar(controllers::ParameterBlock* block, const ScalarField& field, float value);

// Table access by spec (1-D tables report y.count == 1).
struct TableRef {
  controllers::LutAxis* x;
  controllers::LutAxis* y;  // nullptr for 1-D
  float* values;
  int capacity;
};
TableRef GetTable(controllers::ParameterBlock* block, const TableSpec& spec);
int TableValueCount(const controllers::ParameterBlock& block, const TableSpec& spec);

// The shortest decimal file value that converts back to exactly `si`
// (so JSON shows 15 rather than 14.999999657, and still round-trips).
double ReadableValue(float si, UnitConversion to_file, UnitConversion from_file);
// `value` formatted with up to 9 significant digits.
std::string FormatNumber(double value);

}  // namespace ankletune::deploy
