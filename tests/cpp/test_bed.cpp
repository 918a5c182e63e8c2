// Bed preparation: random deposition settled under gravity; volume fraction in the random-packing
// range; kinetic energy below the tolerance; save and reload.
#include <cmath>
#include <cstdio>
#include <string>

#include "catch_compat.hpp"
#include "libsed/bed.hpp"
#include "libsed/io/bed_file.hpp"

TEST_CASE("a quasi-2-D bed settles into a random packing", "[bed]") {
  sed::BedOptions o;
  o.domain.length_x = 40;
  o.domain.width_y = 1;
  o.domain.height_z = 100;
  o.thickness = 8;
  o.seed = 11;
  const sed::Bed bed = sed::prepare_bed(o);
  INFO("phi_b " << bed.volume_fraction << " surface " << bed.surface_height << " t " << bed.settle_time
                << " rattlers " << bed.rattlers << " ke " << bed.kinetic_energy_per_grain);
  CHECK(bed.settled);
  CHECK(bed.kinetic_energy_per_grain < o.kinetic_energy_tolerance);
  CHECK(bed.rattlers <= static_cast<std::size_t>(0.02 * bed.grains.mobile_count()) + 1);
  // Quasi-2-D periodic slab of width 1 d, diameters d(1 +- 0.2), mu = 0.5: measured 0.66-0.69
  // (README). Above 3-D random close packing because grains wider than the slab overlap their
  // own periodic image, which is not a contact.
  CHECK(bed.volume_fraction > 0.62);
  CHECK(bed.volume_fraction < 0.72);
  CHECK(bed.surface_height == Approx(bed.bottom_height + o.thickness).margin(2.0));

  SECTION("save and reload") {
    const std::string path = std::string(SED_TEST_TMPDIR) + "/bed_roundtrip.h5";
    sed::io::save_bed(path, bed);
    const sed::Bed back = sed::io::load_bed(path);
    REQUIRE(back.grains.size() == bed.grains.size());
    for (std::size_t i = 0; i < bed.grains.size(); ++i) {
      CHECK(back.grains.x[i] == bed.grains.x[i]);
      CHECK(back.grains.z[i] == bed.grains.z[i]);
      CHECK(back.grains.vz[i] == bed.grains.vz[i]);
      CHECK(back.grains.diameter[i] == bed.grains.diameter[i]);
      CHECK(back.grains.fixed[i] == bed.grains.fixed[i]);
    }
    CHECK(back.volume_fraction == bed.volume_fraction);
    CHECK(back.domain.length_x == bed.domain.length_x);
    std::remove(path.c_str());
  }
}

TEST_CASE("a 3-D bed settles into a random packing", "[bed]") {
  sed::BedOptions o;
  o.domain.length_x = 10;
  o.domain.width_y = 10;
  o.domain.height_z = 100;
  o.thickness = 6;
  o.seed = 5;
  const sed::Bed bed = sed::prepare_bed(o);
  INFO("phi_b " << bed.volume_fraction << " surface " << bed.surface_height << " t " << bed.settle_time);
  CHECK(bed.settled);
  // Frictional (mu = 0.5) random packing of polydisperse spheres: between random loose (~0.55)
  // and random close (~0.64) packing.
  CHECK(bed.volume_fraction > 0.53);
  CHECK(bed.volume_fraction < 0.645);
}

TEST_CASE("loading a missing or foreign file is a clear error", "[bed][io]") {
  CHECK_THROWS_AS(sed::io::load_bed("/nonexistent/bed.h5"), sed::IoError);
}

TEST_CASE("no grain falls through the rough bottom, whatever the box width", "[bed]") {
  for (double width : {1.0, 1.8, 2.3, 4.0}) {
    sed::BedOptions o;
    o.domain.length_x = 12;
    o.domain.width_y = width;
    o.domain.height_z = 60;
    o.thickness = 4;
    o.seed = 3;
    const auto bed = sed::prepare_bed(o);
    INFO("W_y = " << width);
    CHECK(bed.settled);
    std::size_t on_floor = 0;
    for (std::size_t i = 0; i < bed.grains.size(); ++i)
      if (!bed.grains.fixed[i] && bed.grains.z[i] < 0.5 * bed.grains.diameter[i] + 0.05) ++on_floor;
    CHECK(on_floor == 0);
  }
}

TEST_CASE("beds settle with every contact law and grain-size distribution", "[bed]") {
  for (const char* law : {"linear", "hertz-mindlin"})
    for (const char* dist : {"monodisperse", "lognormal"}) {
      sed::BedOptions o;
      o.domain.length_x = 20;
      o.domain.height_z = 80;
      o.thickness = 5;
      o.contact.law = law;
      o.contact.rolling_friction = std::string(law) == "linear" ? 0.05 : 0.0;
      o.grain_size.distribution = dist;
      const auto bed = sed::prepare_bed(o);
      INFO(law << " " << dist << " phi " << bed.volume_fraction);
      CHECK(bed.settled);
      CHECK(bed.volume_fraction > 0.5);
      CHECK(bed.volume_fraction < 0.8);
    }
}
