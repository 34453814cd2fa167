"""Variance-based stiffness baseline against hand-computed cases."""

import numpy as np
import pytest

from lerobot_impclone.ep.vic import variance_stiffness


def test_stiffness_inverse_to_variance_and_clipped():
    t = np.linspace(0.0, 1.0, 5)
    spread = np.array([0.01, 0.02, 0.1, 1.0, 0.01])  # std of the demos at each instant
    demos = [(np.sin(t) + s * spread)[:, None] for s in (-1.0, 1.0)]  # var = spread^2
    k, mean = variance_stiffness(demos, n=5, k_low=0.1, k_high=10.0)
    np.testing.assert_allclose(mean[:, 0], np.sin(t), atol=1e-12)
    expected = np.clip(10.0 * 0.01**2 / spread**2, 0.1, 10.0)  # [10, 2.5, 0.1, 0.1 (clipped), 10]
    np.testing.assert_allclose(k[:, 0], expected, rtol=1e-9)


def test_identical_demos_give_k_high_and_bad_input_raises():
    demo = np.zeros((30, 2))
    k, _ = variance_stiffness([demo, demo.copy()], n=10, k_high=4.0)
    np.testing.assert_allclose(k, 4.0)
    with pytest.raises(ValueError, match="2 demonstrations"):
        variance_stiffness([demo])
    with pytest.raises(ValueError, match="k_low"):
        variance_stiffness([demo, demo], k_low=5.0, k_high=1.0)
