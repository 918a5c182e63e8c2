"""Bed preparation from Python and the HDF5 bed file layout (read back with h5py)."""
import h5py
import numpy as np
import pytest

import pysed


def test_small_bed_is_settled_and_dense(small_bed):
    bed = small_bed
    assert bed.settled
    assert bed.kinetic_energy_per_grain < 1e-6
    assert 0.62 < bed.volume_fraction < 0.72  # quasi-2-D slab range (README)
    g = bed.grains
    assert g.mobile_count() > 0 and np.all(g.z >= 0)
    # rough bottom of fixed grains under everything mobile
    assert np.all(g.z[g.fixed == 1] < bed.bottom_height)


def test_bed_file_round_trip_and_layout(small_bed, tmp_path):
    path = tmp_path / "bed.h5"
    pysed.save_bed(path, small_bed)
    with h5py.File(path, "r") as f:
        grp = f["bed"]
        assert grp.attrs["format"] == b"pysed-bed" or grp.attrs["format"] == "pysed-bed"
        assert grp.attrs["libsed_version"] in (pysed.__version__, pysed.__version__.encode())
        n = len(small_bed.grains)
        assert grp["position"].shape == (n, 3)
        assert grp["diameter"].shape == (n,)
        np.testing.assert_array_equal(grp["position"][:, 2], small_bed.grains.z)
        assert float(grp.attrs["volume_fraction"]) == small_bed.volume_fraction
    back = pysed.load_bed(path)
    np.testing.assert_array_equal(back.grains.x, small_bed.grains.x)
    np.testing.assert_array_equal(back.grains.fixed, small_bed.grains.fixed)
    assert back.domain.length_x == small_bed.domain.length_x


def test_reloaded_bed_stays_put(small_bed, tmp_path):
    """A saved bed is reusable: reloaded and run on, it does not collapse or explode."""
    path = tmp_path / "bed.h5"
    pysed.save_bed(path, small_bed)
    sim = pysed.Simulation(pysed.load_bed(path))
    sim.run_until(2.0)
    assert sim.kinetic_energy() / len(sim.grains) < 1e-4
    assert np.max(np.abs(sim.grains.z - small_bed.grains.z)) < 0.05


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(pysed.IoError, match="does not exist or is not an HDF5 file"):
        pysed.load_bed(tmp_path / "nope.h5")


@pytest.mark.parametrize("kwargs, fragment", [
    ({"grains": -3}, r"grains = -3 is invalid"),
    ({"thickness": 0.0}, r"bed.thickness = 0 is invalid"),
    ({"grains": 10 ** 6, "domain": {"length_x": 10.0, "height_z": 10.0}}, r"do not fit in the box"),
    ({"grain_size": {"distribution": "bimodal"}}, r"grain_size.distribution = 'bimodal' is unknown"),
    ({"seed": 2 ** 70}, r"seed = \d+ is invalid: must be in \[0, "),
    ({"thickness": "thick"}, r"thickness = 'thick' has the wrong type"),
])
def test_bad_bed_options(kwargs, fragment):
    with pytest.raises(pysed.ParameterError, match=fragment):
        pysed.prepare_bed(**kwargs)


@pytest.mark.parametrize("width", [1.0, 3.0])
def test_a_thin_bed_s_packing_leaves_out_the_rough_bottom_and_a_3d_box_couples_its_fluid(width):
    """A bed too thin for a bulk takes its densest mobile layer for phi_b, not the rough bottom's
    midplane (overlapping fixed grains on a 0.9 d lattice: 0.87 in a 1 d slab, 1.4 in a 3-D box,
    which made q_sat ~ 1 / phi_b too small); and in a 3-D box the fluid accepts the bottom layers
    that those grains overfill (its porosity floored at 0.1): the run used to stop at the first
    fluid update with "phi[1] = 1.13 is invalid"."""
    scene = pysed.scenes.preset("paper-water", shields=0.3, size="small", bed={"thickness": 3.0},
                                domain={"length_x": 20.0, "width_y": width})
    sim = pysed.Simulation(scene)
    assert 0.55 < sim.bed.volume_fraction < 0.8
    summary = sim.run(2.0, sample_interval=0.5)
    assert np.isfinite(summary["q_sat"]) and summary["q_sat"] > 0
