#pragma once
// A settled bed in an HDF5 file, reusable by later runs (h5py-readable). Layout:
//   /bed             group; attributes: format ("pysed-bed"), format_version (1), libsed_version,
//                    length_x, width_y, height_z [d], top, bottom, seed, settled, settle_time,
//                    volume_fraction, surface_height, bottom_height, kinetic_energy_per_grain, rattlers
//   /bed/position    (N, 3) float64 [d]
//   /bed/velocity    (N, 3) float64 [sqrt(g d)]
//   /bed/angular_velocity (N, 3) float64 [sqrt(g/d)]
//   /bed/diameter    (N,) float64 [d]
//   /bed/fixed       (N,) uint8
#include <string>

#include "libsed/bed.hpp"

namespace sed::io {

void save_bed(const std::string& path, const Bed& bed);
Bed load_bed(const std::string& path);

}  // namespace sed::io
