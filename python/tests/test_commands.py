"""The Python API's five long analyses (select, robustness, export_controller, track, simulate)
against the command line's files for the same study: the same numbers, digit for digit, with
the same names; their tables as pandas; their errors as the command line's."""
import csv
import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import trunkfes as tf

SOURCE = Path(os.environ.get("TRUNKFES_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("TRUNKFES_CLI", str(SOURCE / "build" / "trunkfes"))
REFERENCE = SOURCE / "studies" / "reference.toml"
COARSE = SOURCE / "tests" / "data" / "select_coarse.toml"  # the reference candidates on a 10 deg grid


def run_cli(*args):
    subprocess.run([CLI, *map(str, args), "--quiet"] if args[0] != "track" else [CLI, *map(str, args)], check=True,
                   capture_output=True, text=True)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(cell):
    return math.nan if cell == "" else float(cell)


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


@pytest.fixture(scope="module")
def coarse():
    return tf.load_study(str(COARSE))


@pytest.fixture(scope="module")
def reference():
    return tf.load_study(str(REFERENCE))


def test_select_equals_ranking_csv(coarse, tmp_path):
    calls = []
    result = tf.select(coarse, threads=2, progress=lambda done, total: calls.append((done, total)))
    run_cli("select", COARSE, "-o", tmp_path / "select", "--threads", "2")
    rows = read_csv(tmp_path / "select" / "ranking.csv")
    table = result.ranking
    assert len(table) == len(rows) == 8139 and calls and calls[-1][0] == calls[-1][1]
    for name in rows[0]:
        column = table[name]
        for k in range(0, len(rows), 97):  # every 97th set and the last
            for i in (k, len(rows) - 1):
                cell = rows[i][name]
                if name == "channels":
                    assert column[i] == cell
                elif cell in ("0", "1") and column.dtype == bool:
                    assert column[i] == (cell == "1"), (name, i)
                elif name == "reference_case":
                    assert column[i] == (int(cell) if cell else 0)
                else:
                    assert same(float(column[i]), number(cell)), (name, i, column[i], cell)
    best = result.holds(1)
    assert best.shape == (len(result.pitch_deg), len(result.roll_deg)) and best.dtype == bool
    assert int(best.sum()) == table["feasible_postures"][0]
    assert set(result.pareto_front) == {i + 1 for i in range(len(rows)) if rows[i]["pareto"] == "1"}
    assert result.proof["verdicts"] == result.proof["sets"] * result.proof["postures"]
    frame = result.to_pandas()
    assert list(frame.columns) == table.names and len(frame) == len(rows)


def test_robustness_equals_its_files(coarse, tmp_path):
    result = tf.robustness(coarse, samples=20, threads=2)
    run_cli("robustness", COARSE, "--samples", "20", "-o", tmp_path / "rob", "--threads", "2")
    assert result.samples == 20 and result.case_ids == [8]
    case = result.case(8)
    probability = read_csv(tmp_path / "rob" / "case_08_probability.csv")
    nr = len(result.roll_deg)
    for g, row in enumerate(probability):
        i, j = divmod(g, nr)
        assert (float(row["pitch_deg"]), float(row["roll_deg"])) == (result.pitch_deg[i], result.roll_deg[j])
        assert case["probability_held"][i, j] == float(row["probability_held"])
        assert case["nominal_held"][i, j] == (row["nominal_held"] == "1")
        assert case["worst_case_held"][i, j] == (row["worst_case_held"] == "1")
    samples = read_csv(tmp_path / "rob" / "case_08_samples.csv")
    table = case["samples"]
    assert table.names == list(samples[0].keys()) and len(table) == 20
    for k, row in enumerate(samples):
        for name, cell in row.items():
            assert same(float(table[name][k]), number(cell)), (name, k)
    assert case["summary"]["of"] == ["nominal", "worst_case", "p5", "median", "p95"]
    assert len(case["tornado"]) == len(result.parameter_names)
    with pytest.raises(tf.InputError, match="case 12 was not run"):
        result.case(12)


def test_export_controller_equals_controller_json(reference, tmp_path):
    result = tf.export_controller(reference, 8, threads=2)
    run_cli("export-controller", REFERENCE, "--case", "8", "-o", tmp_path / "ctl", "--no-figures", "--threads", "2")
    written = json.loads((tmp_path / "ctl" / "controller.json").read_text())
    assert result.channel_names == [c["name"] for c in written["channels"]]
    assert result.channel_muscles == [c["muscles"] for c in written["channels"]]
    nr = len(result.roll_deg)
    for g in range(len(written["excitation"])):
        i, j = divmod(g, nr)
        assert result.feasible[i, j] == bool(written["feasible"][g])
        assert result.region[i, j] == bool(written["in_region"][g])
        assert list(result.excitation[:, i, j]) == written["excitation"][g]
    error = written["interpolation_error"]
    assert result.interpolation_error["max"] == pytest.approx(error["max"], rel=1e-12)
    assert len(result.nodes) == len(written["excitation"])
    assert list(result.to_pandas().columns) == result.nodes.names


def test_track_equals_its_sto(reference, tmp_path):
    motion = SOURCE / "studies" / "forward_reach.mot"
    result = tf.track(reference, str(motion), 8)
    out = tmp_path / "reach.sto"
    run_cli("track", REFERENCE, motion, "--case", "8", "-o", out)
    written = tf.read_storage(str(out))
    frames = result.frames
    columns = written["columns"]
    for f, row in enumerate(written["data"]):
        assert frames["time"][f] == row[columns.index("time")]
        assert frames["pitch_deg"][f] == row[columns.index("trunk_pitch")]
        assert frames["holdable"][f] == (row[columns.index("holdable")] == 1)
        for channel in result.channel_names:
            expected = row[columns.index(channel)] if frames["holdable"][f] else math.nan
            assert same(frames["excitation:" + channel][f], expected)
    controls = tf.read_storage(str(tmp_path / "reach_controls.sto"))
    assert result.controls.names == controls["columns"]
    np.testing.assert_array_equal(np.column_stack([result.controls[n] for n in result.controls.names]), controls["data"])
    with pytest.raises(tf.InputError, match="inDegrees=yes, but angles='rad'"):
        tf.track(reference, str(motion), 8, angles="rad")


def test_simulate_equals_its_files(reference, tmp_path):
    scenario = SOURCE / "studies" / "scenarios" / "reach.toml"
    result = tf.simulate(reference, 8, str(scenario), threads=2)
    run_cli("simulate", REFERENCE, "--case", "8", "--scenario", scenario, "-o", tmp_path / "sim", "--no-figures",
            "--threads", "2")
    posture = tf.read_storage(str(tmp_path / "sim" / "posture.sto"))
    columns = posture["columns"]
    frames = result.frames
    assert len(frames) == len(posture["data"])
    for name, column in (("pitch_deg", "trunk_pitch"), ("desired_roll_deg", "desired_roll"), ("time", "time")):
        np.testing.assert_array_equal(frames[name], posture["data"][:, columns.index(column)], err_msg=name)
    motion = tf.read_storage(str(tmp_path / "sim" / "motion.mot"))
    for k, name in enumerate(result.coordinate_names):
        np.testing.assert_allclose(result.coordinates[:, k], motion["data"][:, motion["columns"].index(name)],
                                   rtol=1e-14, atol=1e-14, err_msg=name)
    written = json.loads((tmp_path / "sim" / "simulation.json").read_text())
    assert written["verdict"] == ("fell" if result.fell else "held")
    assert result.tracking_error_deg == pytest.approx(written["tracking_error_deg"], rel=1e-12)
    assert list(result.to_pandas().columns) == frames.names


@pytest.mark.parametrize("call", [
    lambda s: tf.select(s, threads=-1), lambda s: tf.robustness(s, threads=300),
    lambda s: tf.export_controller(s, 8, threads=-1), lambda s: tf.simulate(s, 8, "x.toml", threads=1000),
    lambda s: tf.track(s, "x.mot", 8, threads=-2)])
def test_threads_are_bounded_as_on_the_command_line(coarse, call):
    with pytest.raises(tf.InputError, match="threads must be 0 \\(every core\\) to 256"):
        call(coarse)


def test_errors_name_what_is_wrong(reference):
    with pytest.raises(tf.InputError, match="no case with id 99"):
        tf.export_controller(reference, 99)
    with pytest.raises(tf.InputError, match="no \\[select\\] section"):
        tf.select(tf.load_study(str(SOURCE / "studies" / "literature_strength.toml")))
    with pytest.raises(tf.InputError, match="angles must be 'deg' or 'rad'"):
        tf.track(reference, str(SOURCE / "studies" / "forward_reach.mot"), 8, angles="grad")
    with pytest.raises(tf.InputError, match="samples must be"):
        tf.robustness(reference, samples=-5)


def test_tables_name_their_columns(coarse):
    table = tf.select(coarse, threads=2).outside_cases
    assert "case" in table and "nope" not in table
    with pytest.raises(KeyError, match="no column 'nope' \\(columns: case, channels"):
        table["nope"]
    assert list(table.to_dict()) == table.names
