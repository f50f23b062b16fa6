"""Shared fixtures: the `arns` CLI (ARNS_BIN, set by scripts/test-python.sh) and a
finger-press run's recorded stimulus."""

import csv
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# The finger pad sphere of models/scene_touch.xml, the object radius r_c of every
# finger-press contact (tests/cli/replay.rs checks the same).
FINGER_RADIUS_M = 0.008


def arns_bin():
    path = os.environ.get("ARNS_BIN") or shutil.which("arns")
    if not path:
        pytest.skip("the `arns` CLI is needed: set ARNS_BIN (scripts/test-python.sh does)")
    return path


@pytest.fixture(scope="session")
def cli():
    return arns_bin()


def resolved_scenario(name):
    """`arns show NAME`: the scenario with every default and its base resolved (the committed
    files extend abstract bases and hold only what differs)."""
    out = subprocess.run([arns_bin(), "show", name], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.fixture(scope="session")
def finger_press(cli, tmp_path_factory):
    """Runs `arns run finger-press`, writes its stimulus (the run's own t, depth_m and t_ac
    text, r_c = the finger's 8 mm) and its `arns` section; returns their paths."""
    d = tmp_path_factory.mktemp("finger-press")
    run_csv = d / "run.csv"
    subprocess.run(
        [cli, "run", "finger-press", "--no-rrd", "--csv", str(run_csv)],
        check=True, cwd=d, stdout=subprocess.DEVNULL,
    )
    shown = subprocess.run(
        [cli, "show", "finger-press"], check=True, capture_output=True, text=True
    ).stdout
    config = d / "arns.json"
    config.write_text(json.dumps(json.loads(shown)["arns"], indent=2))
    stim = d / "stimulus.csv"
    with open(run_csv, newline="") as f, open(stim, "w", newline="") as out:
        rows = csv.DictReader(f)
        out.write("t,depth_m,radius_m,t_ac\n")
        for r in rows:
            out.write(f"{r['t']},{r['depth_m']},{FINGER_RADIUS_M},{r['t_ac']}\n")
    return {"dir": d, "run": run_csv, "stimulus": stim, "config": config}
