import numpy as np
import pytest

from lerobot_impclone.metrics.force import contact_lost, f_avg, force_height_slope, wipe_force


def test_f_avg_matches_the_paper_formula_on_the_contact_window():
    dt = 0.002
    force = np.zeros(1000)
    force[200:800] = 4.0
    force[500] = 0.2  # a dip below threshold inside the window still counts
    phase = np.ones(1000, int)
    m = wipe_force(force, dt, phase)
    assert m.t_s == pytest.approx(200 * dt) and m.t_f == pytest.approx(799 * dt)
    expected = dt / (599 * dt) * force[200:800].sum()
    assert m.f_avg == pytest.approx(expected)
    assert not m.contact_lost and m.contact_fraction == pytest.approx(599 / 1000)


def test_only_the_wiping_phase_counts():
    force = np.full(300, 5.0)
    phase = np.array([0] * 100 + [1] * 100 + [2] * 100)
    force[100:200] = 2.0
    assert f_avg(force, phase=phase) == pytest.approx(2.0 * 100 / 99)


def test_no_contact_is_zero_force_and_lost():
    force = np.full(100, 0.3)
    assert f_avg(force) == 0.0
    assert contact_lost(force)
    assert np.isnan(wipe_force(force).t_s)


def test_force_height_slope_in_newton_per_cm():
    offsets = np.array([-0.04, 0.0, 0.04, 0.04])
    forces = 3.0 + 0.5 * offsets * 100  # 0.5 N/cm
    assert force_height_slope(offsets, forces) == pytest.approx(0.5)
