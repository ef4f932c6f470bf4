// Text for `inspect` and `diff` (see parameter_report.h).
#include "deploy/parameter_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "deploy/parameter_fields.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;
namespace {

std::string Hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

std::string AxisText(const c::LutAxis& a, const AxisSpec& s) {
  const double lo = s.to_file(static_cast<double>(a.min));
  const double hi = s.to_file(static_cast<double>(c::AxisMax(a)));
  return std::string(s.quantity) + " " + FormatNumber(lo) + " .. " + FormatNumber(hi) + " " +
         s.unit + " (" + std::to_string(a.count) + " nodes)";
}

std::string FileValue(float si, UnitConversion to, UnitConversion from) {
  return FormatNumber(ReadableValue(si, to, from));
}

}  // namespace

std::string DescribeParameterSet(const ParameterSet& set, const std::string& name,
                                 ParameterFormat format) {
  const c::ParameterBlock& b = set.block;
  std::string s;
  s += name + ": parameter set (" + ParameterFormatName(format) + ", schema " +
       std::to_string(b.schema_version) + ", " + std::to_string(sizeof b) + "-byte block)\n";
  const c::ParameterFault fault = c::ValidateParameterBlock(b);
  s += "  parameter_set_id " + std::to_string(b.parameter_set_id) + ", generation " +
       std::to_string(b.generation) + ", crc32 " + Hex32(b.crc32) + ", device validator: " +
       (fault == c::ParameterFault::kNone ? std::string("valid") : c::ParameterFaultName(fault)) +
       "\n";
  char fw[64];
  std::snprintf(fw, sizeof fw, "0x%08x .. 0x%08x", set.firmware_min, set.firmware_max);
  s += std::string("  firmware compatibility ") + fw + "\n";
  const Provenance& p = set.provenance;
  s += "provenance\n";
  s += "  device_serial '" + p.device_serial + "', subject '" + p.subject + "', terrain '" +
       p.terrain + "'\n";
  s += "  created " + (p.created_utc.empty() ? std::string("(unknown)") : p.created_utc) +
       " by ankletune " + (p.tool_version.empty() ? std::string("(unknown)") : p.tool_version) +
       "\n";
  for (const SourceRecord& r : p.sources) {
    s += "  source " + r.role + ": " + r.path + " (" + r.hash + ")\n";
  }
  if (format == ParameterFormat::kBinary) s += "  (a binary image carries no provenance)\n";
  std::string group;
  for (const ScalarField& f : ScalarFields()) {
    if (group != f.group) {
      group = f.group;
      s += group + "\n";
    }
    s += "  " + std::string(f.key) + " = " + FileValue(GetScalar(b, f), f.to_file, f.from_file) +
         " " + f.unit + "\n";
  }
  s += std::string("interpolation ") +
       (b.interpolation == static_cast<uint8_t>(c::Interpolation::kCubic) ? "cubic" : "linear") +
       "\n";
  c::ParameterBlock copy = b;
  for (const TableSpec& spec : TableSpecs()) {
    TableRef t = GetTable(&copy, spec);
    const int n = TableValueCount(b, spec);
    double lo = 0.0;
    double hi = 0.0;
    for (int i = 0; i < n; ++i) {
      const double v = spec.values_to_file(static_cast<double>(t.values[i]));
      lo = i == 0 ? v : std::min(lo, v);
      hi = i == 0 ? v : std::max(hi, v);
    }
    s += std::string(spec.name) + ": " + spec.values_key + " = f(" + AxisText(*t.x, spec.x);
    if (spec.two_d) s += ", " + AxisText(*t.y, spec.y);
    s += "), values " + FormatNumber(lo) + " .. " + FormatNumber(hi) + " " + spec.values_unit +
         "\n";
  }
  return s;
}

std::vector<std::string> DiffParameterSets(const ParameterSet& a, const ParameterSet& b) {
  std::vector<std::string> out;
  auto text = [&](const std::string& what, const std::string& x, const std::string& y) {
    if (x != y) out.push_back(what + ": " + x + " -> " + y);
  };
  text("schema_version", std::to_string(a.block.schema_version),
       std::to_string(b.block.schema_version));
  text("parameter_set_id", std::to_string(a.block.parameter_set_id),
       std::to_string(b.block.parameter_set_id));
  text("generation", std::to_string(a.block.generation), std::to_string(b.block.generation));
  text("firmware_compat.min", Hex32(a.firmware_min), Hex32(b.firmware_min));
  text("firmware_compat.max", Hex32(a.firmware_max), Hex32(b.firmware_max));
  text("provenance.device_serial", a.provenance.device_serial, b.provenance.device_serial);
  text("provenance.subject", a.provenance.subject, b.provenance.subject);
  text("provenance.terrain", a.provenance.terrain, b.provenance.terrain);
  text("provenance.created_utc", a.provenance.created_utc, b.provenance.created_utc);
  text("provenance.tool_version", a.provenance.tool_version, b.provenance.tool_version);
  auto sources = [](const Provenance& p) {
    std::string s;
    for (const SourceRecord& r : p.sources) s += (s.empty() ? "" : ", ") + r.role + " " + r.hash;
    return s.empty() ? std::string("(none)") : s;
  };
  text("provenance.sources", sources(a.provenance), sources(b.provenance));
  text("interpolation", std::to_string(a.block.interpolation), std::to_string(b.block.interpolation));
  for (const ScalarField& f : ScalarFields()) {
    const float x = GetScalar(a.block, f);
    const float y = GetScalar(b.block, f);
    if (x != y) {
      out.push_back(std::string(f.group) + "." + f.key + ": " +
                    FileValue(x, f.to_file, f.from_file) + " -> " +
                    FileValue(y, f.to_file, f.from_file) + " " + f.unit);
    }
  }
  c::ParameterBlock ca = a.block;
  c::ParameterBlock cb = b.block;
  for (const TableSpec& spec : TableSpecs()) {
    TableRef ta = GetTable(&ca, spec);
    TableRef tb = GetTable(&cb, spec);
    const std::string name = spec.name;
    const bool same_x = std::memcmp(ta.x, tb.x, sizeof *ta.x) == 0;
    const bool same_y = !spec.two_d || std::memcmp(ta.y, tb.y, sizeof *ta.y) == 0;
    if (!same_x) {
      out.push_back(name + ".x: " + AxisText(*ta.x, spec.x) + " -> " + AxisText(*tb.x, spec.x));
    }
    if (!same_y) {
      out.push_back(name + ".y: " + AxisText(*ta.y, spec.y) + " -> " + AxisText(*tb.y, spec.y));
    }
    if (!same_x || !same_y) {
      out.push_back(name + "." + spec.values_key + ": grid changed, values not compared node by node");
      continue;
    }
    const int n = TableValueCount(ca, spec);
    const int ny = spec.two_d ? ta.y->count : 1;
    int changed = 0;
    double worst = 0.0;
    int worst_i = -1;
    for (int i = 0; i < n; ++i) {
      if (ta.values[i] == tb.values[i]) continue;
      ++changed;
      const double d = std::fabs(spec.values_to_file(static_cast<double>(tb.values[i])) -
                                 spec.values_to_file(static_cast<double>(ta.values[i])));
      if (worst_i < 0 || d > worst) {
        worst = d;
        worst_i = i;
      }
    }
    if (changed == 0) continue;
    const int ix = worst_i / ny;
    const int iy = worst_i % ny;
    std::string at = std::string(spec.x.quantity) + " = " +
                     FormatNumber(spec.x.to_file(static_cast<double>(c::AxisNode(*ta.x, ix))));
    if (spec.two_d) {
      at += ", " + std::string(spec.y.quantity) + " = " +
            FormatNumber(spec.y.to_file(static_cast<double>(c::AxisNode(*ta.y, iy))));
    }
    out.push_back(name + "." + spec.values_key + ": " + std::to_string(changed) + " of " +
                  std::to_string(n) + " values changed, largest |change| " + FormatNumber(worst) +
                  " " + spec.values_unit + " at " + at + " (" +
                  FormatNumber(spec.values_to_file(static_cast<double>(ta.values[worst_i]))) +
                  " -> " +
                  FormatNumber(spec.values_to_file(static_cast<double>(tb.values[worst_i]))) + ")");
  }
  return out;
}

}  // namespace ankletune::deploy
