#include "libsed/domain.hpp"

#include <algorithm>

#include "libsed/error.hpp"

namespace sed {

std::vector<std::string> top_boundary_names() { return {"open", "lid"}; }
std::vector<std::string> bottom_boundary_names() { return {"rough", "flat"}; }

void DomainOptions::validate(double max_diameter) const {
  check_range("domain.length_x", length_x, max_diameter, INFINITY, true, false,
              "d; at least the largest grain diameter");
  check_range("domain.width_y", width_y, max_diameter / 20.0, INFINITY, true, false,
              "d; at least 1/20 of the largest grain diameter");
  check_range("domain.height_z", height_z, max_diameter, INFINITY, true, false,
              "d; at least the largest grain diameter");
  const auto tops = top_boundary_names(), bottoms = bottom_boundary_names();
  if (std::find(tops.begin(), tops.end(), top) == tops.end()) throw unknown_name_error("domain.top", top, tops);
  if (std::find(bottoms.begin(), bottoms.end(), bottom) == bottoms.end())
    throw unknown_name_error("domain.bottom", bottom, bottoms);
}

}  // namespace sed
