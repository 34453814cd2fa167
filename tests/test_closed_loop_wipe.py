"""The issue's closed-loop claim, end to end at smoke size: simulated demos -> EP dataset -> lerobot-train -> one
impclone-dagger round -> lerobot-train -> impclone-eval. A learned EP policy of each backbone keeps contact at the
nominal board height with a force near the demonstrations' (scripts/train_eval_wipe.py --small; a few minutes)."""

import csv
import importlib.util
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "train_eval_wipe.py"


@pytest.mark.timeout(1200)
def test_dagger_ep_policies_keep_contact_in_closed_loop(tmp_path):
    spec = importlib.util.spec_from_file_location("train_eval_wipe", SCRIPT)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    script.main(["--out", str(tmp_path), "--small", "--action-spaces", "ep"])

    rows = {r["policy"]: r for r in csv.DictReader(open(tmp_path / "results.csv"))}
    demo = float((tmp_path / "results.md").read_text().split("F_avg = ")[1].split(" N")[0])
    assert 3.0 < demo < 5.0  # the operator presses ~4 N (sim/operator.py)
    for name in ("motion_copy_ep", "ilbit_ep_dagger1", "mamba_bilateral_ep_dagger1"):
        row = rows[name]
        assert row["success"] == "True", row
        assert 0.5 * demo < float(row["f_avg_N"]) < 1.5 * demo, row
    assert {"ilbit_ep", "mamba_bilateral_ep"} <= set(rows)  # the demonstrations-only policies ran too
