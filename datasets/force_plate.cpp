#include "datasets/force_plate.h"

#include <cmath>
#include <sstream>

#include "datasets/input_error.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

Vec3 Add(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 Sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 Mul(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Vec3 Normalized(const Vec3& a) { return Mul(a, 1.0 / std::sqrt(Dot(a, a))); }

// Plate axes in the lab frame from the corners (see the header).
struct Frame {
  Vec3 x, y, z;
  Vec3 ToLab(const Vec3& p) const { return Add(Add(Mul(x, p.x), Mul(y, p.y)), Mul(z, p.z)); }
};

Frame PlateFrame(const ForcePlateGeometry& g) {
  const auto& c = g.corners_m;
  Frame f;
  f.x = Normalized(Sub(c[0], c[1]));
  Vec3 y = Sub(c[0], c[3]);
  y = Sub(y, Mul(f.x, Dot(y, f.x)));  // corners are measured: re-orthogonalise
  f.y = Normalized(y);
  f.z = Cross(f.x, f.y);
  return f;
}

// Conversion factor from a moment channel's unit to N·m.
double MomentToNm(const std::string& unit) {
  if (unit == "Nmm" || unit == "N.mm" || unit == "Nmm ") return units::MmToM(1.0);
  return 1.0;
}

double LengthToM(const c3d::File& f) {
  const c3d::Parameter* pu = f.Find("POINT", "UNITS");
  if (pu && !pu->strings.empty() && pu->strings[0] == "m") return 1.0;
  return units::MmToM(1.0);
}

}  // namespace

bool ForcePlateOptions::IsValid(std::string* error) const {
  std::ostringstream msg;
  if (!(min_vertical_force_n >= 0.0)) {
    msg << "min_vertical_force_n = " << min_vertical_force_n << ", expected >= 0";
  } else if (lab_up_axis < 0 || lab_up_axis > 2) {
    msg << "lab_up_axis = " << lab_up_axis << ", expected 0, 1 or 2";
  } else if (lab_up_sign != 1.0 && lab_up_sign != -1.0) {
    msg << "lab_up_sign = " << lab_up_sign << ", expected +1 or -1";
  } else {
    return true;
  }
  if (error) *error = msg.str();
  return false;
}

Vec3 ForcePlateGeometry::Centre() const {
  Vec3 c{0.0, 0.0, 0.0};
  for (const auto& p : corners_m) c = Add(c, p);
  return Mul(c, 0.25);
}

bool ForcePlateGeometry::Contains(const Vec3& lab_point_m, double margin_m) const {
  const Frame f = PlateFrame(*this);
  const Vec3 rel = Sub(lab_point_m, Centre());
  double half_x = 0.0, half_y = 0.0;
  for (const auto& c : corners_m) {
    const Vec3 d = Sub(c, Centre());
    half_x = std::max(half_x, std::fabs(Dot(d, f.x)));
    half_y = std::max(half_y, std::fabs(Dot(d, f.y)));
  }
  return std::fabs(Dot(rel, f.x)) <= half_x + margin_m &&
         std::fabs(Dot(rel, f.y)) <= half_y + margin_m;
}

std::vector<ForcePlateGeometry> ReadForcePlateGeometry(const c3d::File& file) {
  std::vector<ForcePlateGeometry> plates;
  const c3d::Parameter* used = file.Find("FORCE_PLATFORM", "USED");
  if (!used || used->numbers.empty()) return plates;
  const auto n = static_cast<size_t>(used->AsUnsigned(0));
  if (n == 0) return plates;
  auto fail = [&](const c3d::Parameter* p, const std::string& name, const std::string& what) {
    throw InputError(file.path + ": byte " + std::to_string(p ? p->file_offset : 0) +
                     ": parameter FORCE_PLATFORM:" + name + ": " + what);
  };
  const c3d::Parameter* type = file.Find("FORCE_PLATFORM", "TYPE");
  const c3d::Parameter* corners = file.Find("FORCE_PLATFORM", "CORNERS");
  const c3d::Parameter* origin = file.Find("FORCE_PLATFORM", "ORIGIN");
  const c3d::Parameter* channel = file.Find("FORCE_PLATFORM", "CHANNEL");
  const c3d::Parameter* cal = file.Find("FORCE_PLATFORM", "CAL_MATRIX");
  if (!type || type->numbers.size() < n) fail(type ? type : used, "TYPE", "needs one value per plate (USED = " + std::to_string(n) + ")");
  if (!corners || corners->numbers.size() < 12 * n) fail(corners ? corners : used, "CORNERS", "needs 3 x 4 values per plate");
  if (!origin || origin->numbers.size() < 3 * n) fail(origin ? origin : used, "ORIGIN", "needs 3 values per plate");
  if (!channel) fail(used, "CHANNEL", "missing");
  const size_t rows = channel->dimensions.empty() ? 1 : static_cast<size_t>(channel->dimensions[0]);
  if (channel->numbers.size() < rows * n) fail(channel, "CHANNEL", "needs a column per plate");
  const double to_m = LengthToM(file);
  for (size_t p = 0; p < n; ++p) {
    ForcePlateGeometry g;
    g.type = static_cast<int>(type->numbers[p]);
    size_t needed = 0;
    if (g.type == 2 || g.type == 4) needed = 6;
    else if (g.type == 3) needed = 8;
    else fail(type, "TYPE", "plate " + std::to_string(p + 1) + " has type " + std::to_string(g.type) + ", supported: 2, 3, 4");
    if (rows < needed) fail(channel, "CHANNEL", "plate " + std::to_string(p + 1) + " of type " + std::to_string(g.type) + " needs " + std::to_string(needed) + " channels, the parameter has " + std::to_string(rows));
    for (int k = 0; k < 4; ++k) {
      const size_t b = 12 * p + 3 * static_cast<size_t>(k);
      g.corners_m[static_cast<size_t>(k)] = Vec3{corners->numbers[b] * to_m, corners->numbers[b + 1] * to_m,
                                                 corners->numbers[b + 2] * to_m};
    }
    g.origin_m = Vec3{origin->numbers[3 * p] * to_m, origin->numbers[3 * p + 1] * to_m,
                      origin->numbers[3 * p + 2] * to_m};
    for (size_t c = 0; c < needed; ++c) {
      const int ch = static_cast<int>(channel->numbers[rows * p + c]) - 1;
      if (ch < 0 || static_cast<size_t>(ch) >= file.analog_channel_count()) {
        fail(channel, "CHANNEL", "plate " + std::to_string(p + 1) + " channel " + std::to_string(ch + 1) + " is outside 1.." + std::to_string(file.analog_channel_count()) + " (ANALOG:USED)");
      }
      g.channels.push_back(ch);
    }
    if (g.type == 4) {
      if (!cal || cal->numbers.size() < 36 * (p + 1)) fail(cal ? cal : type, "CAL_MATRIX", "type 4 plate " + std::to_string(p + 1) + " needs a 6 x 6 matrix");
      g.cal_matrix.assign(cal->numbers.begin() + static_cast<long>(36 * p),
                          cal->numbers.begin() + static_cast<long>(36 * (p + 1)));
    }
    const Frame f = PlateFrame(g);
    if (!std::isfinite(Dot(f.z, f.z)) || std::fabs(Dot(f.z, f.z) - 1.0) > 1e-6) {
      fail(corners, "CORNERS", "plate " + std::to_string(p + 1) + " corners do not span a plane");
    }
    plates.push_back(std::move(g));
  }
  return plates;
}

std::vector<ForcePlateTrack> ComputeForcePlates(const c3d::File& file,
                                                const ForcePlateOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("force plate options: " + error);
  const auto geometry = ReadForcePlateGeometry(file);
  Vec3 up{0.0, 0.0, 0.0};
  (options.lab_up_axis == 0 ? up.x : options.lab_up_axis == 1 ? up.y : up.z) = options.lab_up_sign;
  const size_t frames = file.frame_count;
  const size_t spf = file.analog_samples_per_frame;
  size_t zero_first = 0, zero_last = 0;
  if (const c3d::Parameter* z = file.Find("FORCE_PLATFORM", "ZERO"); z && z->numbers.size() >= 2) {
    zero_first = static_cast<size_t>(std::max(0.0, z->AsUnsigned(0)));
    zero_last = static_cast<size_t>(std::max(0.0, z->AsUnsigned(1)));
  }
  std::vector<ForcePlateTrack> tracks;
  for (size_t p = 0; p < geometry.size(); ++p) {
    ForcePlateTrack t;
    t.plate = p;
    t.geometry = geometry[p];
    const ForcePlateGeometry& g = t.geometry;
    const Frame fr = PlateFrame(g);
    // +1 if the plate z axis points down into the plate (the usual case).
    const double down = Dot(fr.z, up) <= 0.0 ? 1.0 : -1.0;
    const double h = -down * std::fabs(g.origin_m.z);  // surface height above O along plate z
    Vec3 o = g.origin_m;                                // O relative to the surface centre
    if (o.z * down < 0.0) o = Mul(o, -1.0);             // the file's z has the other sign
    if (g.type == 3) o = Vec3{0.0, 0.0, o.z};
    const Vec3 o_lab = Add(g.Centre(), fr.ToLab(o));
    double m_scale = 1.0;
    if (g.type == 2 || g.type == 4) {
      const size_t ch = static_cast<size_t>(g.channels[3]);
      m_scale = ch < file.analog_units.size() ? MomentToNm(file.analog_units[ch]) : 1.0;
    }
    t.force_n.resize(frames);
    t.vertical_force_n.resize(frames);
    t.cop_m.resize(frames);
    std::vector<Vec3> moment(frames), force_plate(frames);  // plate axes
    // FORCE_PLATFORM:ZERO = (first, last) 1-based frames whose mean is each
    // channel's baseline; last < first (e.g. the common "1 0") disables it.
    std::vector<double> baseline(g.channels.size(), 0.0);
    if (zero_first >= 1 && zero_last >= zero_first && zero_last <= frames && spf > 0) {
      for (size_t k = 0; k < g.channels.size(); ++k) {
        double sum = 0.0;
        size_t n = 0;
        for (size_t sample = (zero_first - 1) * spf; sample < zero_last * spf; ++sample, ++n) {
          sum += file.Analog(sample, static_cast<size_t>(g.channels[k]));
        }
        baseline[k] = sum / static_cast<double>(n);
      }
    }
    for (size_t i = 0; i < frames; ++i) {
      double w[6] = {0, 0, 0, 0, 0, 0};
      for (size_t s = 0; s < spf; ++s) {
        const size_t sample = i * spf + s;
        auto a = [&](size_t k) {
          return file.Analog(sample, static_cast<size_t>(g.channels[k])) - baseline[k];
        };
        if (g.type == 2) {
          for (size_t k = 0; k < 6; ++k) w[k] += a(k) * (k < 3 ? 1.0 : m_scale);
        } else if (g.type == 4) {
          for (size_t r = 0; r < 6; ++r) {
            double v = 0.0;
            for (size_t c = 0; c < 6; ++c) v += g.cal_matrix[r + 6 * c] * a(c);
            w[r] += v * (r < 3 ? 1.0 : m_scale);
          }
        } else {
          const double fx12 = a(0), fx34 = a(1), fy14 = a(2), fy23 = a(3);
          const double fz1 = a(4), fz2 = a(5), fz3 = a(6), fz4 = a(7);
          const double ka = g.origin_m.x, kb = g.origin_m.y;
          w[0] += fx12 + fx34;
          w[1] += fy14 + fy23;
          w[2] += fz1 + fz2 + fz3 + fz4;
          w[3] += kb * (fz1 + fz2 - fz3 - fz4);
          w[4] += ka * (-fz1 + fz2 + fz3 - fz4);
          w[5] += kb * (-fx12 + fx34) + ka * (fy14 - fy23);
        }
      }
      for (double& v : w) v /= static_cast<double>(spf == 0 ? 1 : spf);
      force_plate[i] = Vec3{w[0], w[1], w[2]};
      t.force_n[i] = fr.ToLab(force_plate[i]);
      moment[i] = Vec3{w[3], w[4], w[5]};
    }
    // Which sign is the reaction on the subject: the larger loads must push up.
    double up_sum = 0.0;
    for (const auto& f : t.force_n) up_sum += Dot(f, up);
    if (up_sum < 0.0) {
      t.sign_flipped = true;
      for (auto& f : t.force_n) f = Mul(f, -1.0);
    }
    for (size_t i = 0; i < frames; ++i) {
      t.vertical_force_n[i] = Dot(t.force_n[i], up);
      if (!(t.vertical_force_n[i] >= options.min_vertical_force_n)) continue;
      // CoP from the plate-frame wrench as measured (a sign flip of the
      // whole wrench leaves it unchanged).
      const Vec3& f = force_plate[i];
      const double xp = (h * f.x - moment[i].y) / f.z;
      const double yp = (h * f.y + moment[i].x) / f.z;
      t.cop_m[i] = Add(o_lab, fr.ToLab(Vec3{xp, yp, h}));
    }
    tracks.push_back(std::move(t));
  }
  return tracks;
}

}  // namespace ankletune::datasets
