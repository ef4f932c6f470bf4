// What `ankletune inspect` and `ankletune diff` print about parameter sets:
// every field with its file unit (deploy/parameter_fields.h), the tables as
// axis ranges and value ranges, the provenance, the CRC and the validator's
// verdict; a diff lists each changed field "old -> new unit" and, per table,
// how many values changed and the largest change with its grid node.
#pragma once

#include <string>
#include <vector>

#include "deploy/parameter_set.h"

namespace ankletune::deploy {

std::string DescribeParameterSet(const ParameterSet& set, const std::string& name,
                                 ParameterFormat format);
// One line per difference; empty when the two sets are the same.
std::vector<std::string> DiffParameterSets(const ParameterSet& a, const ParameterSet& b);

}  // namespace ankletune::deploy
