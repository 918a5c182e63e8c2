#include "libsed/io/bed_file.hpp"

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "libsed/error.hpp"
#include "libsed/version.hpp"

namespace sed::io {

namespace {

// Owns an HDF5 identifier and closes it with the matching function.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t i, herr_t (*c)(hid_t), const std::string& what) : id(i), close(c) {
    if (id < 0) throw IoError("HDF5: cannot " + what);
  }
  ~Handle() {
    if (id >= 0) close(id);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
};

void attr_double(hid_t loc, const char* name, double v) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "create a dataspace");
  Handle a(H5Acreate2(loc, name, H5T_NATIVE_DOUBLE, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
           std::string("create attribute ") + name);
  H5Awrite(a.id, H5T_NATIVE_DOUBLE, &v);
}
void attr_string(hid_t loc, const char* name, const std::string& v) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "copy a string type");
  H5Tset_size(type.id, v.empty() ? 1 : v.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "create a dataspace");
  Handle a(H5Acreate2(loc, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
           std::string("create attribute ") + name);
  H5Awrite(a.id, type.id, v.empty() ? "" : v.c_str());
}
double read_double(hid_t loc, const char* name) {
  if (H5Aexists(loc, name) <= 0) throw IoError(std::string("bed file: attribute '") + name + "' is missing");
  Handle a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
  double v = 0;
  H5Aread(a.id, H5T_NATIVE_DOUBLE, &v);
  return v;
}
std::string read_string(hid_t loc, const char* name) {
  if (H5Aexists(loc, name) <= 0) throw IoError(std::string("bed file: attribute '") + name + "' is missing");
  Handle a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
  Handle type(H5Aget_type(a.id), H5Tclose, "read a type");
  const std::size_t size = H5Tget_size(type.id);
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose, "copy a string type");
  H5Tset_size(mem.id, size + 1);
  std::string s(size + 1, '\0');
  H5Aread(a.id, mem.id, s.data());
  s.resize(std::string(s.c_str()).size());
  return s;
}

template <class V>
void write_dataset(hid_t loc, const char* name, const V& data, std::size_t cols, hid_t type) {
  const hsize_t dims[2] = {data.size() / cols, cols};
  Handle space(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), H5Sclose, "create a dataspace");
  Handle d(H5Dcreate2(loc, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
           std::string("create dataset ") + name);
  if (!data.empty()) H5Dwrite(d.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
}
template <class T>
std::vector<T> read_dataset(hid_t loc, const char* name, std::size_t cols, hid_t type) {
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) throw IoError(std::string("bed file: dataset '") + name + "' is missing");
  Handle d(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose, std::string("open dataset ") + name);
  Handle space(H5Dget_space(d.id), H5Sclose, "read a dataspace");
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(space.id, dims, nullptr);
  if (rank < 1 || (cols > 1 && (rank != 2 || dims[1] != cols)))
    throw IoError(std::string("bed file: dataset '") + name + "' has the wrong shape");
  std::vector<T> v(dims[0] * cols);
  if (!v.empty()) H5Dread(d.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  return v;
}

template <class V>
std::vector<double> interleave(const V& a, const V& b, const V& c) {
  std::vector<double> v(3 * a.size());
  for (std::size_t i = 0; i < a.size(); ++i) v[3 * i] = a[i], v[3 * i + 1] = b[i], v[3 * i + 2] = c[i];
  return v;
}

}  // namespace

void save_bed(const std::string& path, const Bed& bed) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
              "create file '" + path + "'");
  Handle grp(H5Gcreate2(file.id, "bed", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create group /bed");
  attr_string(grp.id, "format", "pysed-bed");
  attr_double(grp.id, "format_version", 1);
  attr_string(grp.id, "libsed_version", version());
  attr_double(grp.id, "length_x", bed.domain.length_x);
  attr_double(grp.id, "width_y", bed.domain.width_y);
  attr_double(grp.id, "height_z", bed.domain.height_z);
  attr_string(grp.id, "top", bed.domain.top);
  attr_string(grp.id, "bottom", bed.domain.bottom);
  attr_double(grp.id, "seed", static_cast<double>(bed.seed));
  attr_double(grp.id, "settled", bed.settled ? 1 : 0);
  attr_double(grp.id, "settle_time", bed.settle_time);
  attr_double(grp.id, "kinetic_energy_per_grain", bed.kinetic_energy_per_grain);
  attr_double(grp.id, "rattlers", static_cast<double>(bed.rattlers));
  attr_double(grp.id, "volume_fraction", bed.volume_fraction);
  attr_double(grp.id, "surface_height", bed.surface_height);
  attr_double(grp.id, "bottom_height", bed.bottom_height);
  const Grains& g = bed.grains;
  write_dataset(grp.id, "position", interleave(g.x, g.y, g.z), 3, H5T_NATIVE_DOUBLE);
  write_dataset(grp.id, "velocity", interleave(g.vx, g.vy, g.vz), 3, H5T_NATIVE_DOUBLE);
  write_dataset(grp.id, "angular_velocity", interleave(g.wx, g.wy, g.wz), 3, H5T_NATIVE_DOUBLE);
  write_dataset(grp.id, "diameter", g.diameter, 1, H5T_NATIVE_DOUBLE);
  write_dataset(grp.id, "fixed", g.fixed, 1, H5T_NATIVE_UINT8);
}

Bed load_bed(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0) throw IoError("bed file '" + path + "' does not exist or is not an HDF5 file");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open file '" + path + "'");
  if (H5Lexists(file.id, "bed", H5P_DEFAULT) <= 0) throw IoError("file '" + path + "' has no /bed group");
  Handle grp(H5Gopen2(file.id, "bed", H5P_DEFAULT), H5Gclose, "open group /bed");
  if (read_string(grp.id, "format") != "pysed-bed") throw IoError("file '" + path + "' is not a pysed bed file");
  Bed bed;
  bed.domain.length_x = read_double(grp.id, "length_x");
  bed.domain.width_y = read_double(grp.id, "width_y");
  bed.domain.height_z = read_double(grp.id, "height_z");
  bed.domain.top = read_string(grp.id, "top");
  bed.domain.bottom = read_string(grp.id, "bottom");
  bed.seed = static_cast<std::uint64_t>(read_double(grp.id, "seed"));
  bed.settled = read_double(grp.id, "settled") != 0;
  bed.settle_time = read_double(grp.id, "settle_time");
  bed.kinetic_energy_per_grain = read_double(grp.id, "kinetic_energy_per_grain");
  bed.rattlers = static_cast<std::size_t>(read_double(grp.id, "rattlers"));
  bed.volume_fraction = read_double(grp.id, "volume_fraction");
  bed.surface_height = read_double(grp.id, "surface_height");
  bed.bottom_height = read_double(grp.id, "bottom_height");
  const auto pos = read_dataset<double>(grp.id, "position", 3, H5T_NATIVE_DOUBLE);
  const auto vel = read_dataset<double>(grp.id, "velocity", 3, H5T_NATIVE_DOUBLE);
  const auto ang = read_dataset<double>(grp.id, "angular_velocity", 3, H5T_NATIVE_DOUBLE);
  const auto dia = read_dataset<double>(grp.id, "diameter", 1, H5T_NATIVE_DOUBLE);
  const auto fix = read_dataset<std::uint8_t>(grp.id, "fixed", 1, H5T_NATIVE_UINT8);
  const std::size_t n = dia.size();
  if (pos.size() != 3 * n || vel.size() != 3 * n || ang.size() != 3 * n || fix.size() != n)
    throw IoError("bed file '" + path + "': datasets have inconsistent lengths");
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = bed.grains.add(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], dia[i], fix[i] != 0);
    bed.grains.vx[k] = vel[3 * i], bed.grains.vy[k] = vel[3 * i + 1], bed.grains.vz[k] = vel[3 * i + 2];
    bed.grains.wx[k] = ang[3 * i], bed.grains.wy[k] = ang[3 * i + 1], bed.grains.wz[k] = ang[3 * i + 2];
  }
  bed.domain.validate(0.0);
  return bed;
}

}  // namespace sed::io
