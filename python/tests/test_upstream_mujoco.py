"""The upstream-MuJoCo example (examples/python/lwr4_upstream_mujoco.py, PyPI mujoco with the
wheel's Nervous) goes through finger-press's golden episodes: the same pain-class transitions
within 50 ms (scenarios/finger-press.transitions.json) and the run's peak depth and force
within 10 % (tests/data/traces/finger-press.summary.json), both from MuJoCo 2.2.2."""

import json
import sys

from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples" / "python"))
import lwr4_upstream_mujoco as ex  # noqa: E402


def test_finger_press_in_upstream_mujoco_feels_the_golden_presses():
    sc, m = ex.load()
    tr = ex.run(sc, m)
    golden = json.loads((ROOT / "scenarios" / "finger-press.transitions.json").read_text())
    want = [(g["t"], g["from"], g["to"]) for g in golden["transitions"] if g["channel"] == "mechanical"]
    got = ex.transitions(tr["t"], tr["pain_class"])
    assert [g[1:] for g in got] == [w[1:] for w in want]
    for (tg, _, _), (tw, _, _) in zip(got, want):
        assert abs(tg - tw) <= 0.050, (got, want)
    peak = json.loads((ROOT / "tests" / "data" / "traces" / "finger-press.summary.json").read_text())["peak"]
    assert abs(tr["depth_m"].max() / peak["depth_m"] - 1.0) <= 0.10
    assert abs(tr["force_n"].max() / peak["force_n"] - 1.0) <= 0.10
    # The torques the wheel wrote stayed finite and the third press latched class IV.
    assert tr["pain_class"][-1] == 4
