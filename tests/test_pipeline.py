"""The loop closes: a wiping demo, annotated by the particle filter, replayed through EP execution and through
trajectory replay (DESIGN.md "Physics the simulator must get right"; issue: within 20 % of the demo's F_avg)."""

import numpy as np
import pytest

from lerobot_impclone.metrics.force import force_height_slope
from lerobot_impclone.pipeline import run_sim_pipeline


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("pipeline")
    res = run_sim_pipeline(out, n_demos=1, offsets=(-0.06, 0.0, 0.06), n_particles=300, seed=0, duration=8.0)
    return out, {(r.method, r.board_offset): r for r in res}


def test_replays_at_the_demo_height_reproduce_its_force(results):
    _, r = results
    demo = r[("demo", 0.0)].f_avg
    assert 1.0 < demo < 10.0
    assert r[("ep", 0.0)].f_avg == pytest.approx(demo, rel=0.2)
    assert r[("trajectory", 0.0)].f_avg == pytest.approx(demo, rel=0.2)


def test_ep_force_varies_less_with_board_height_than_trajectory_replay(results):
    """K_eq (a few Nm/rad) is far softer than the replay spring J Kp / Kf (22 Nm/rad on J2)."""
    _, r = results
    offsets = np.array([-0.06, 0.0, 0.06])
    slope = {m: force_height_slope(offsets, [r[(m, o)].f_avg for o in offsets]) for m in ("ep", "trajectory")}
    assert 0 < slope["ep"] < 0.5 * slope["trajectory"]
    assert r[("ep", -0.06)].f_avg > 0.5  # EP keeps pushing into the lowered board


def test_outputs_written(results):
    out, _ = results
    for name in ("wipe_replay.csv", "wipe_replay.png", "wipe_ep_recovery.png"):
        assert (out / name).stat().st_size > 0
    rows = (out / "wipe_replay.csv").read_text().strip().splitlines()
    assert rows[0] == "method,board_offset_m,f_avg_N" and len(rows) == 1 + 1 + 2 * 3
