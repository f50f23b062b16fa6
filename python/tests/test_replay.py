"""arns.replay against `arns replay` on finger-press's recorded stimulus: bit for bit, for a
CSV path, a pandas DataFrame and a numpy structured array; errors with the CLI's messages.
And a run's own CSV (`arns run S --csv`) of the skin scenarios two-contacts, forearm-bump
and pinch, replayed with the resolved scenario (`arns show S`): every patch's class as the
CLI's replay and as the run gives it."""

import csv
import json
import subprocess

import numpy as np
import pandas as pd
import pytest

import arns
from conftest import resolved_scenario


def read_csv_exact(path):
    """A CSV as a DataFrame, every number parsed by Python's float() (exact for the shortest
    round-trip text Rust writes)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return pd.DataFrame({name: np.array([float(r[i]) for r in rows[1:]])
                         for i, name in enumerate(rows[0])})


def read_trace(path):
    return read_csv_exact(path)


def assert_same_bits(got, want):
    assert list(got.dtype.names if hasattr(got, "dtype") and got.dtype.names else got.columns) == arns.OUTPUT_COLUMNS
    assert len(got) == len(want)
    for name in arns.OUTPUT_COLUMNS:
        g = np.asarray(got[name])
        w = np.asarray(want[name])
        if name.endswith("_class"):
            assert np.array_equal(g.astype(np.int64), w.astype(np.int64)), name
        else:
            assert g.dtype == np.float64
            assert np.array_equal(g.view(np.uint64), w.astype(np.float64).view(np.uint64)), name


@pytest.fixture(scope="module")
def cli_trace(cli, finger_press):
    out = finger_press["dir"] / "cli-trace.csv"
    subprocess.run(
        [cli, "replay", str(finger_press["stimulus"]), "--out", str(out),
         "--config", str(finger_press["config"])],
        check=True, stdout=subprocess.DEVNULL,
    )
    return out


def test_csv_path_equals_cli_bit_for_bit(finger_press, cli_trace, tmp_path):
    cfg = arns.Config(finger_press["config"])
    out = tmp_path / "py-trace.csv"
    got = arns.replay(finger_press["stimulus"], cfg, out=out)
    want = read_trace(cli_trace)
    assert len(got) == 24000
    # The press reaches class IV (latched) and the spike columns are not trivial.
    assert got["pain_class"].max() == 4 and got["r_delta"].max() > 0
    assert_same_bits(got, want)
    assert out.read_bytes() == cli_trace.read_bytes()


def test_dataframe_and_structured_array_equal_cli(finger_press, cli_trace):
    cfg = arns.Config(finger_press["config"])
    df = read_csv_exact(finger_press["stimulus"])
    want = read_trace(cli_trace)
    got_df = arns.replay(df, cfg)
    assert isinstance(got_df, pd.DataFrame)
    assert_same_bits(got_df, want)
    # Structured array: the fields are strided views of the records.
    rec = df.to_records(index=False)
    got_rec = arns.replay(rec, cfg)
    assert isinstance(got_rec, np.ndarray) and got_rec.dtype.names is not None
    assert_same_bits(got_rec, want)
    # Any column order, and a dict of columns.
    got_dict = arns.replay({k: df[k].to_numpy() for k in ["t_ac", "depth_m", "t", "radius_m"]}, cfg)
    assert_same_bits(got_dict, want)


def test_perception_stepped_by_hand_equals_replay(finger_press):
    cfg = arns.Config(finger_press["config"])
    df = read_csv_exact(finger_press["stimulus"])
    want = arns.replay(df, cfg)
    dt = df["t"][1] - df["t"][0]
    p = arns.Perception(cfg, dt)
    pains = np.empty(len(df), dtype=np.uint8)
    xi = np.empty(len(df))
    for i, (d, r, tac) in enumerate(zip(df["depth_m"], df["radius_m"], df["t_ac"])):
        pains[i] = p.step(d, r, tac)
        xi[i] = p.spikes[3]
    assert np.array_equal(pains, want["pain_class"].to_numpy())
    assert np.array_equal(xi, want["xi"].to_numpy())


def cli_error(cli, args):
    r = subprocess.run([cli, *args], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith("error: ")
    return line[len("error: "):]


def test_bad_config_raises_the_cli_message(cli, finger_press, tmp_path):
    raw = arns.Config().to_dict()
    raw["tissue"]["effective_depth_factor"] = -1.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(raw))
    want = cli_error(cli, ["replay", str(finger_press["stimulus"]), "--out",
                           str(tmp_path / "x.csv"), "--config", str(bad)])
    with pytest.raises(arns.ConfigError) as e:
        arns.Config(bad)
    assert str(e.value) == want
    assert want == f"{bad}: tissue.effective_depth_factor: got -1, expected finite and >= 1"
    # A dict: the same message without the file.
    with pytest.raises(arns.ConfigError) as e:
        arns.Config(raw)
    assert f"{bad}: {e.value}" == want


def test_bad_config_type_names_the_json_path(cli, finger_press, tmp_path):
    raw = arns.Config().to_dict()
    raw["control"]["classes"][1]["k_q"]["p"] = "fast"
    bad = tmp_path / "bad-type.json"
    bad.write_text(json.dumps(raw))
    want = cli_error(cli, ["replay", str(finger_press["stimulus"]), "--out",
                           str(tmp_path / "x.csv"), "--config", str(bad)])
    with pytest.raises(arns.ConfigError) as e:
        arns.Config(str(bad))
    assert str(e.value) == want
    assert "at `control.classes[1].k_q.p`" in want
    with pytest.raises(arns.ConfigError) as e:
        arns.Config.from_json(bad.read_text())
    assert f"{bad}: {e.value}" == want


def test_config_round_trips_print_config(cli):
    printed = subprocess.run([cli, "replay", "--print-config"], check=True,
                             capture_output=True, text=True).stdout
    assert arns.Config().to_json() == printed.rstrip("\n")
    assert arns.Config.from_json(printed) == arns.Config()


def test_bad_stimulus_rows_name_the_row_and_column():
    t = np.arange(5) * 1e-3
    d = np.array([0.0, 1e-4, -2e-4, 0.0, 0.0])
    with pytest.raises(arns.StimulusError) as e:
        arns.replay({"t": t, "depth_m": d})
    assert str(e.value) == (
        "stimulus: row 2, column `depth_m`: -0.0002 m is negative, expected a penetration depth >= 0 m"
    )
    with pytest.raises(arns.StimulusError, match="missing column `depth_m`"):
        arns.replay(pd.DataFrame({"t": t}))
    with pytest.raises(arns.StimulusError, match="unknown column `force`"):
        arns.replay({"t": t, "depth_m": 0 * t, "force": t})
    t_bad = t.copy()
    t_bad[3] = t_bad[2]
    with pytest.raises(arns.StimulusError, match="row 3, column `t`: .* expected strictly increasing"):
        arns.replay({"t": t_bad, "depth_m": 0 * t})
    with pytest.raises(arns.StimulusError, match="row 1, column `t_ac`: inf is not finite"):
        arns.replay({"t": t, "depth_m": 0 * t, "t_ac": [1700, np.inf, 0, 0, 0]})


# ---------------------------------------------------------------- a run's own CSV

SKIN_RUNS = ["two-contacts", "forearm-bump", "pinch"]


def read_text_columns(path):
    """A CSV's columns as the text of their cells."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(rows[0])}


@pytest.fixture(scope="module", params=SKIN_RUNS)
def skin_run(request, cli, tmp_path_factory):
    """`arns run S --csv run.csv` and `arns replay run.csv --scenario S --out cli.csv`."""
    name = request.param
    d = tmp_path_factory.mktemp(name)
    run = d / "run.csv"
    subprocess.run([cli, "run", name, "--no-rrd", "--csv", str(run)],
                   check=True, cwd=d, stdout=subprocess.DEVNULL)
    out = d / "cli.csv"
    subprocess.run([cli, "replay", str(run), "--scenario", name, "--out", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    return {"name": name, "run": run, "cli": out}


def test_run_csv_replay_gives_the_clis_and_the_runs_patch_classes(skin_run, tmp_path):
    scenario = resolved_scenario(skin_run["name"])
    out = tmp_path / "py.csv"
    got = arns.replay(skin_run["run"], scenario=scenario, out=out)
    want = read_text_columns(skin_run["cli"])
    run = read_text_columns(skin_run["run"])
    assert isinstance(got, np.ndarray) and list(got.dtype.names) == list(want)
    classes = [c for c in want if c.startswith("pain_class.")]
    assert classes == ["pain_class.fingertip", "pain_class.forearm", "pain_class.upperarm"]
    for c in classes:
        assert got[c].dtype == np.uint8
        assert [str(v) for v in got[c]] == want[c], c
        assert want[c] == run[c], c
    assert any(v != "1" for v in want["pain_class.forearm"]), "the forearm felt pain"
    # The same file as the CLI's, byte for byte (every column, floats bit for bit).
    assert out.read_bytes() == skin_run["cli"].read_bytes()
    # The resolved scenario as a file gives the same.
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps(scenario))
    again = arns.replay(str(skin_run["run"]), scenario=path)
    for c in got.dtype.names:
        assert np.array_equal(again[c], got[c]), c


def test_run_csv_errors(skin_run, finger_press, tmp_path):
    scenario = resolved_scenario(skin_run["name"])
    with pytest.raises(arns.StimulusError, match="a run's CSV .* scenario="):
        arns.replay(skin_run["run"])
    with pytest.raises(ValueError, match="give one"):
        arns.replay(skin_run["run"], arns.Config(), scenario=scenario)
    # Another scenario's patches: the first slot column it does not have.
    with pytest.raises(arns.StimulusError, match=r"line 1: column `felt_key\.fingertip\.1`"):
        arns.replay(skin_run["run"], scenario=resolved_scenario("finger-press"))
    # A scenario that is not resolved, or a bad value in it: the JSON path.
    with pytest.raises(arns.ConfigError, match="at `extends`.*arns show"):
        arns.replay(skin_run["run"], scenario={**scenario, "extends": "base"})
    bad = json.loads(json.dumps(scenario))
    bad["robot"]["patches"]["forearm"]["max_contacts"] = "four"
    with pytest.raises(arns.ConfigError, match=r"at `robot\.patches\.forearm\.max_contacts`"):
        arns.replay(skin_run["run"], scenario=bad)
    # A fingertip scenario with a one-patch stimulus: replayed with its `arns` section.
    fp = resolved_scenario("finger-press")
    cfg = arns.Config(finger_press["config"])
    assert np.array_equal(arns.replay(finger_press["stimulus"], scenario=fp),
                          arns.replay(finger_press["stimulus"], cfg))
