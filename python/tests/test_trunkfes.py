"""`import trunkfes` against independent readings: the model file parsed by Python's own XML
reader, moment arms against finite differences of lengths, the command line's printed and
written results, invariants of the solution, and the GIL released while a study runs."""
import csv
import math
import os
import re
import subprocess
import sys
import threading
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import trunkfes as tf

SOURCE = Path(os.environ.get("TRUNKFES_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("TRUNKFES_CLI", str(SOURCE / "build" / "trunkfes"))
REFERENCE = SOURCE / "studies" / "reference.toml"


@pytest.fixture(scope="module")
def study():
    return tf.builtin_study()


@pytest.fixture(scope="module")
def seated(study):
    return tf.Seated(study)


def test_model_names_match_the_file_read_by_python():
    model = tf.load_model(str(SOURCE / "models" / "seated_trunk_hip.osim"))
    root = ET.parse(SOURCE / "models" / "seated_trunk_hip.osim").getroot()
    muscles = [e.get("name") for e in root.iter() if e.tag.endswith("Muscle") and e.get("name")]
    coordinates = [e.get("name") for e in root.iter("Coordinate")]
    assert model.muscles == muscles and len(muscles) == 36
    assert model.coordinates == coordinates
    assert model.muscles == tf.builtin_model().muscles
    params = model.muscle_parameters["ES_r"]
    fmax = float(next(e for e in root.iter() if e.get("name") == "ES_r").find("max_isometric_force").text)
    assert params["max_isometric_force"] == fmax


def test_moment_arms_are_minus_the_length_derivative():
    # OpenSim's moment arm about a free coordinate: r = -dl/dq, its coupled coordinates following.
    # Central differences on the lengths (h = 1e-6 rad) agree with the analytic moment arms within
    # the C++ tests' 1e-6 m (tests/test_muscle_geometry.cpp); the latissimus' geodesic over the
    # chest ellipsoid is solved by shooting to about 1e-7 m, the rest to rounding.
    model = tf.builtin_model()
    base = model.evaluate()
    names = base["coordinate_names"]
    q0 = dict(zip(names, base["coordinates_rad"]))
    free = base["free_coordinate_names"]
    assert free == model.free_coordinates and len(free) == 4
    h = 1e-6
    for k, name in enumerate(free):
        up = model.evaluate(q_rad={name: q0[name] + h})["lengths"]
        down = model.evaluate(q_rad={name: q0[name] - h})["lengths"]
        fd = -(up - down) / (2 * h)
        np.testing.assert_allclose(base["moment_arms_free"][:, k], fd, rtol=0, atol=1e-6, err_msg=name)
        assert np.abs(fd).max() > 0.01  # every free coordinate is crossed by some muscle
    # A coordinate that moves nothing else (the pelvis): its joint-level moment arm is the same.
    p = names.index("pelvic_pitch")
    np.testing.assert_allclose(base["moment_arms"][:, p], base["moment_arms_free"][:, free.index("pelvic_pitch")],
                               rtol=0, atol=1e-15)


def test_angles_are_degrees_at_the_interface():
    # Every angle is in degrees unless its name ends in _rad; translations stay in m. The knees
    # (Coupled in OpenSim's terms) are angles too.
    model = tf.builtin_model()
    units = dict(zip(model.coordinates, model.coordinate_units))
    assert set(units.values()) == {"deg"} and units["knee_flexion_r"] == "deg"
    assert model.coordinate_ranges["pelvic_pitch"] == (-45.0, 45.0)
    np.testing.assert_allclose(np.radians(model.coordinate_ranges["pelvic_pitch"]),
                               model.coordinate_ranges_rad["pelvic_pitch"], rtol=1e-15)
    np.testing.assert_allclose(np.radians(model.default_coordinates), model.default_coordinates_rad, rtol=1e-15)
    assert model.default_coordinates[model.coordinates.index("knee_flexion_r")] == pytest.approx(64.0, abs=1e-12)
    in_deg = model.evaluate({"pelvic_pitch": 10.0})
    in_rad = model.evaluate(q_rad={"pelvic_pitch": math.radians(10.0)})
    np.testing.assert_allclose(in_deg["lengths"], in_rad["lengths"], rtol=0, atol=1e-15)
    assert in_deg["coordinates"][0] == pytest.approx(10.0, abs=1e-12)
    assert in_deg["coordinates_rad"][0] == pytest.approx(math.radians(10.0), abs=1e-15)
    full = model.evaluate(list(in_deg["coordinates"]))
    np.testing.assert_allclose(full["lengths"], in_deg["lengths"], rtol=0, atol=1e-15)
    with pytest.raises(tf.InputError, match="not both"):
        model.evaluate({"pelvic_pitch": 1.0}, q_rad={"pelvic_pitch": 0.1})
    pennation = model.muscle_parameters["ES_r"]["pennation_angle_at_optimal_deg"]
    assert pennation == pytest.approx(13.0, abs=1e-9)
    seated = tf.Seated(tf.builtin_study())
    posture = seated.evaluate(20.0, 0.0)
    np.testing.assert_allclose(np.radians(posture["coordinates"]), posture["coordinates_rad"], rtol=1e-15, atol=0)


def test_solve_matches_the_command_line(seated):
    solution = seated.solve(8, 20.0, 0.0)
    out = subprocess.run([CLI, "posture", str(REFERENCE), "--case", "8", "--pitch", "20", "--roll", "0"],
                         capture_output=True, text=True, check=True).stdout
    printed = float(re.search(r"maximum hand load: ([0-9.e+-]+) N", out).group(1))
    assert solution["feasible"]
    assert f"{solution['max_load']:.6g}" == f"{printed:.6g}"
    for name, value in zip(solution["channel_names"], solution["excitation"]):
        line = re.search(rf"^\s*{re.escape(name)}\s+([0-9.e+-]+)", out, re.M)
        assert line, name
        assert f"{value:.3f}" == line.group(1)  # printed with 3 decimals


def test_solution_invariants(study, seated):
    fmax = tf.builtin_model().muscle_parameters
    solution = seated.solve(1, 10.0, 5.0)
    assert solution["feasible"]
    u = solution["excitation"]
    assert np.all(u >= 0) and np.all(u <= 1)
    # The objective is the sum over muscles of (F / Fmax)^2.
    ratios = [f / fmax[n]["max_isometric_force"] for n, f in zip(solution["muscle_names"], solution["force"])]
    assert solution["objective"] == pytest.approx(sum(r * r for r in ratios), rel=1e-12)
    assert solution["constraint_moment"].shape == (len(seated.coupled_levels), 3)
    # The moments about the DOFs: required = -(gravity + passive).
    np.testing.assert_allclose(solution["required_moment"], -(solution["gravity_moment"] + solution["passive_moment"]),
                               rtol=0, atol=1e-12)
    evaluated = seated.evaluate(10.0, 5.0)
    np.testing.assert_array_equal(evaluated["required_moment"], solution["required_moment"])
    skipped = seated.solve(1, 10.0, 5.0, max_load=False)
    assert math.isnan(skipped["max_load"]) and skipped["objective"] == solution["objective"]


def test_study_equals_the_written_tables(study, tmp_path):
    result = tf.run_study(study, cases=[8], threads=2)
    out = tmp_path / "study"
    subprocess.run([CLI, "study", str(REFERENCE), "--cases", "8", "-o", str(out)], check=True, capture_output=True)
    with open(out / "case_08.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    case = result.case(8)
    assert case["excitation"].shape == (len(case["channel_names"]), len(result.pitch_deg), len(result.roll_deg))
    assert len(rows) == len(result.pitch_deg) * len(result.roll_deg)
    compared = 0
    for row in rows:
        i = list(result.pitch_deg).index(float(row["pitch_deg"]))
        j = list(result.roll_deg).index(float(row["roll_deg"]))
        assert bool(int(row["feasible"])) == case["feasible"][i, j]
        if not case["feasible"][i, j]:
            assert np.isnan(case["excitation"][:, i, j]).all()
            continue
        for k, name in enumerate(case["channel_names"]):
            assert float(row["excitation:" + name]) == case["excitation"][k, i, j]  # shortest round trip: exact
        assert float(row["max_load_N"]) == case["max_load"][i, j]
        compared += 1
    assert compared > len(rows) // 2  # case 8 holds most of the grid: the comparison is not a few postures
    summary = case["summary"]
    assert summary["feasible_count"] == int(case["feasible"].sum())


def test_strength_profile_applies_to_the_study_model(tmp_path):
    # The literature profile scales the hip extensors x1.80 and the abdominals x1.36: the same study
    # with the seed strengths holds less in the hands, and the CLI gives the same numbers.
    literature = SOURCE / "studies" / "literature_strength.toml"
    text = literature.read_text().replace('strength = "literature"', 'strength = "seed"')
    text = text.replace('"../models/', '"' + str(SOURCE / "models") + '/')
    seed = tmp_path / "seed.toml"
    seed.write_text(text)
    strong = tf.Seated(tf.load_study(str(literature))).solve(8, 0.0, 0.0)["max_load"]
    weak = tf.Seated(tf.load_study(str(seed))).solve(8, 0.0, 0.0)["max_load"]
    assert strong > 1.2 * weak
    out = subprocess.run([CLI, "posture", str(literature), "--case", "8", "--pitch", "0", "--roll", "0"],
                         check=True, capture_output=True, text=True).stdout
    load = float(re.search(r"maximum hand load: ([0-9.]+) N", out).group(1))
    assert load == pytest.approx(strong, abs=5e-4)


def test_run_study_refuses_a_case_listed_twice(study):
    # As the command line's --cases: running case 1 twice would give it twice in the result.
    with pytest.raises(tf.InputError, match="run_study: case 1 is listed twice"):
        tf.run_study(study, cases=[1, 8, 1], threads=1)


def _study_on_grid(tmp_path, step):
    text = REFERENCE.read_text().replace('"../models/', '"' + str(SOURCE / "models") + '/')
    text = text.replace("pitch_deg = { from = -25, to = 55, step = 1 }", "pitch_deg = { from = -25, to = 55, step = %s }" % step)
    text = text.replace("roll_deg = { from = 0, to = 20, step = 1 }", "roll_deg = { from = 0, to = 20, step = %s }" % step)
    path = tmp_path / "grid.toml"
    path.write_text(text)
    return tf.load_study(str(path))


def test_run_study_says_its_size_and_refuses_what_cannot_fit(tmp_path):
    # As the command line's study: the estimate first; a run that needs more memory than there is
    # raises InputError unless force=True. 400 million postures of every solution held.
    small = _study_on_grid(tmp_path, 5)
    size = tf.estimate_study(small, cases=[8], threads=1)
    assert size["postures"] == 17 * 5 and size["cases"] == 2 and size["threads"] == 1
    assert size["seconds"] > 0 and size["memory_bytes"] > 0
    huge = _study_on_grid(tmp_path, 0.002)
    assert tf.estimate_study(huge, cases=[8])["memory_bytes"] > 1e11
    with pytest.raises(tf.InputError, match=r"run_study: study reference needs an estimated .* GB of memory .* force=True"):
        tf.run_study(huge, cases=[8])


def test_run_study_reports_progress(tmp_path):
    # progress(done, total) as blocks of posture solves finish, ending at the total.
    calls = []
    tf.run_study(_study_on_grid(tmp_path, 5), cases=[8], threads=1, progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (2 * 85, 2 * 85)
    assert all(a[0] < b[0] for a, b in zip(calls, calls[1:]))


def test_model_evaluate_refuses_what_lies_outside_the_ranges():
    # As posture: NaN or 1e300 is refused with the coordinate and its range, not computed.
    model = tf.builtin_model()
    for value in (float("nan"), 1e300):
        with pytest.raises(tf.InputError, match=r"evaluate: coordinate 'pelvic_pitch' at .* deg, outside its range"):
            model.evaluate({"pelvic_pitch": value})
    assert model.evaluate({"pelvic_pitch": 0.1})["lengths"].size == len(model.muscles)
    # A value that is no number: InputError (and so trunkfes.Error), not pybind's bare RuntimeError.
    with pytest.raises(tf.InputError, match="a value of the wrong type: .*str"):
        model.evaluate({"pelvic_pitch": "ten"})


def test_run_study_bounds_its_threads(study):
    # As the command line: 0 (every core) to 256; what lies outside is refused before any work.
    for threads in (-1, 257, 100000):
        with pytest.raises(tf.InputError, match="threads must be 0 \\(every core\\) to 256, not " + str(threads)):
            tf.run_study(study, cases=[8], threads=threads)


def test_errors_are_python_exceptions_with_the_message(seated):
    with pytest.raises(tf.InputError, match="posture angles must be finite"):
        seated.solve(8, float("nan"), 0.0)
    with pytest.raises(tf.InputError, match="no case with id 99"):
        seated.solve(99, 0.0, 0.0)
    with pytest.raises(tf.InputError, match="cannot open the model file"):
        tf.load_model("/nonexistent/model.osim")
    with pytest.raises(tf.Error):
        tf.load_study("/nonexistent/study.toml")
    with pytest.raises(tf.InputError, match="no coordinate 'knee'"):
        tf.builtin_model().evaluate({"knee": 0.1})
    assert issubclass(tf.InputError, tf.Error) and issubclass(tf.Error, RuntimeError)


def test_storage_read_like_numpy(tmp_path):
    path = SOURCE / "studies" / "forward_reach.mot"
    table = tf.read_storage(str(path))
    lines = path.read_text().splitlines()
    end = lines.index("endheader")
    labels = lines[end + 1].split("\t") if "\t" in lines[end + 1] else lines[end + 1].split()
    data = np.loadtxt(lines[end + 2:], ndmin=2)
    assert table["columns"] == labels
    np.testing.assert_array_equal(table["data"], data)
    assert table["in_degrees"] is True


def test_gil_released_while_a_study_runs(study):
    # With a huge switch interval the running thread keeps the GIL unless it lets go of it: the
    # main thread, woken by the event just before run_study, can run only if run_study released it.
    old = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    try:
        entered, state = threading.Event(), {"done": False}

        def work():
            entered.set()
            tf.run_study(study, cases=[1, 8], threads=1)
            state["done"] = True

        worker = threading.Thread(target=work)
        worker.start()
        entered.wait()
        ran_during_study = not state["done"]
        worker.join()
    finally:
        sys.setswitchinterval(old)
    assert ran_during_study
    assert state["done"]


def test_example_reproduces_the_case_8_map(tmp_path):
    pytest.importorskip("matplotlib")
    subprocess.run([sys.executable, str(SOURCE / "examples" / "case8_excitation_map.py"), "--out", str(tmp_path)],
                   check=True, env=dict(os.environ, MPLBACKEND="Agg"))
    png = tmp_path / "case_08_excitation_map.png"
    assert png.exists() and png.stat().st_size > 10000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
