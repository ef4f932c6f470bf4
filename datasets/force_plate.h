// Force plates of a C3D file: ground reaction force and centre of pressure in
// the lab frame, per plate, at the point (marker) rate.
//
// Geometry (C3D specification, FORCE_PLATFORM group):
//   CORNERS (3,4,n)  lab coordinates of the four corners; corner 1 is in the
//                    plate's +x+y quadrant, 2 in -x+y, 3 in -x-y, 4 in +x-y,
//                    so x = c1 - c2, y = c1 - c4, z = x × y (points down
//                    into the plate for AMTI, Bertec and Kistler plates).
//   ORIGIN (3,n)     where the transducer origin O lies relative to the
//                    centre of the working surface, in plate axes (types 2
//                    and 4); for type 3 (a, b, az0) = the Kistler sensor
//                    offsets and the surface height. Files disagree on the
//                    sign of z, so the surface is always taken on the side
//                    the load comes from: |ORIGIN z| above O.
//   CHANNEL (6|8,n)  1-based ANALOG channels of each plate.
//   CAL_MATRIX (6,6,n) type 4: [F; M] = C · raw, C(i, j) stored at
//                    i + 6 j (first index fastest).
//   ZERO (2)         1-based first and last frame whose mean is subtracted
//                    from every plate channel; last < first disables it.
// Types: 2 = Fx Fy Fz Mx My Mz about O; 4 = six raw channels through
// CAL_MATRIX; 3 = Kistler fx12 fx34 fy14 fy23 fz1 fz2 fz3 fz4, with
//   Fx = fx12 + fx34, Fy = fy14 + fy23, Fz = fz1 + fz2 + fz3 + fz4,
//   Mx = b (fz1 + fz2 - fz3 - fz4), My = a (-fz1 + fz2 + fz3 - fz4),
//   Mz = b (-fx12 + fx34) + a (fy14 - fy23).
// Centre of pressure on the surface, plate axes, relative to O, with the
// surface at height h = -|ORIGIN z| along the plate's z:
//   x_p = (h Fx - My) / Fz,   y_p = (h Fy + Mx) / Fz.
// The wrench is averaged over the analog samples of each point frame (the
// CoP of the mean wrench), then the CoP is computed; it is NaN while the
// vertical force is below ForcePlateOptions::min_vertical_force_n.
// Forces are the reaction on the subject (positive up when loaded); a plate
// whose channels carry the opposite sign is flipped and reported.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "datasets/c3d_reader.h"
#include "datasets/session.h"

namespace ankletune::datasets {

struct ForcePlateOptions {
  double min_vertical_force_n = 20.0;
  // Lab axis that points up (0 x, 1 y, 2 z) and its sign.
  int lab_up_axis = 2;
  double lab_up_sign = 1.0;

  bool IsValid(std::string* error) const;
};

struct ForcePlateGeometry {
  int type = 2;
  std::array<Vec3, 4> corners_m;     // lab frame
  Vec3 origin_m;                     // as in the file, plate axes
  std::vector<int> channels;         // 0-based analog channel indices
  std::vector<double> cal_matrix;    // 36 values, type 4 only
  Vec3 Centre() const;
  // Whether a lab point lies inside the plate outline (projected on the
  // plate plane), with `margin_m` added on each side.
  bool Contains(const Vec3& lab_point_m, double margin_m = 0.0) const;
};

struct ForcePlateTrack {
  size_t plate = 0;                 // 0-based
  ForcePlateGeometry geometry;
  std::vector<Vec3> force_n;        // reaction on the subject, lab axes
  std::vector<double> vertical_force_n;
  std::vector<Vec3> cop_m;          // lab frame, NaN below the threshold
  bool sign_flipped = false;        // channels carried the action force
};

// The plates described in FORCE_PLATFORM (empty if the group is absent).
// Throws InputError naming the parameter for a type other than 2, 3, 4, a
// channel outside ANALOG:USED, or missing CORNERS/ORIGIN/CHANNEL entries.
std::vector<ForcePlateGeometry> ReadForcePlateGeometry(const c3d::File& file);

// Every plate's force and CoP at the point rate (file.frame_count samples).
std::vector<ForcePlateTrack> ComputeForcePlates(const c3d::File& file,
                                                const ForcePlateOptions& options = {});

}  // namespace ankletune::datasets
