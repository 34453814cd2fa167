"""DTW-RMSE against hand-computed answers on tiny sequences, and the paper's preprocessing."""

import numpy as np
import pytest

from lerobot_impclone.metrics import dtw_rmse, reference_trajectory, resample_linear
from lerobot_impclone.metrics.dtw import N_REFERENCE


def test_identical_and_time_shifted_series_have_zero_error():
    r = np.array([0.0, 0.0, 1.0, 0.0])
    assert dtw_rmse(r, r) == 0.0
    shifted = np.array([0.0, 1.0, 0.0, 0.0])  # plain RMSE would be sqrt(2/4)
    assert dtw_rmse(shifted, r) == 0.0


def test_hand_computed_path_and_rmse():
    from dtaidistance import dtw

    r, s = np.array([0.0, 1.0, 2.0]), np.array([0.0, 2.0])
    # Both optimal paths cost 1 over L = 3 pairs; dtaidistance returns this one (the tie-break we document).
    assert [tuple(p) for p in dtw.warping_path(r, s)] == [(0, 0), (1, 0), (2, 1)]
    assert dtw_rmse(s, r, resample=False) == pytest.approx(np.sqrt(1 / 3))
    assert dtw_rmse(s, r) == 0.0  # resampled to length 3, s becomes [0, 1, 2]


def test_constant_offset_and_sign_flip():
    r = np.full(5, 2.0)
    assert dtw_rmse(np.full(9, 2.5), r) == pytest.approx(0.5)
    follower = -np.array([0.0, 1.0, 3.0, 1.0])
    leader_reference = np.array([0.0, 1.0, 3.0, 1.0])
    assert dtw_rmse(follower, leader_reference, flip_reference_sign=True) == 0.0
    assert dtw_rmse(follower, leader_reference) > 1.0


def test_per_joint_output():
    r = np.stack([np.zeros(4), np.ones(4)], axis=1)
    s = np.stack([np.full(4, 0.3), np.ones(4)], axis=1)
    np.testing.assert_allclose(dtw_rmse(s, r), [0.3, 0.0])
    with pytest.raises(ValueError, match="shape"):
        dtw_rmse(np.zeros((4, 2)), np.zeros((4, 3)))


def test_reference_is_mean_of_resampled_trials():
    ramp_a, ramp_b = np.linspace(0.0, 1.0, 101), np.linspace(0.0, 3.0, 37)  # different lengths
    ref = reference_trajectory([ramp_a, ramp_b])
    assert ref.shape == (N_REFERENCE,)
    np.testing.assert_allclose(ref, np.linspace(0.0, 2.0, N_REFERENCE))
    two_d = resample_linear(np.stack([ramp_a, -ramp_a], axis=1), 11)
    np.testing.assert_allclose(two_d, np.stack([np.linspace(0, 1, 11), -np.linspace(0, 1, 11)], axis=1))
    with pytest.raises(ValueError):
        resample_linear(np.zeros(1))
