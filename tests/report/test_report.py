"""The interactive study report in a real browser: headless Chromium opens index.html
of a reference-study results folder from file:// (no network, no server), sorts the case table,
clicks known postures on the map and checks that what the page shows equals case_NN.csv to the
printed digits (and, on the mirrored side, the other side's channels), overlays a second case, and
finds no console error. A screenshot is kept in the build folder.

Needs chromium, chromium-driver and python3-selenium (Debian); skipped, saying so, when they are
absent, except under CI=true, where their absence fails the test.
"""
import csv
import re
import os
import shutil
import subprocess
import tempfile

import pytest

CLI = os.environ.get("TRUNKFES_CLI", "")
SOURCE = os.environ.get("TRUNKFES_SOURCE_DIR", "")
SCREENSHOT = os.environ.get("TRUNKFES_REPORT_SCREENSHOT", "")
DRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"


def browser_missing():
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "python3-selenium is not installed"
    if not os.path.exists(DRIVER):
        return "chromium-driver is not installed"
    if not (shutil.which("chromium") or os.path.exists("/usr/bin/chromium")):
        return "chromium is not installed"
    return ""


MISSING = browser_missing()
if MISSING:
    if os.environ.get("CI") == "true":
        raise RuntimeError("the browser test cannot run under CI: " + MISSING)
    pytest.skip("the browser test is skipped: " + MISSING, allow_module_level=True)

from selenium import webdriver  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402


@pytest.fixture(scope="module")
def results():
    assert CLI, "TRUNKFES_CLI names the trunkfes binary"
    folder = tempfile.mkdtemp(prefix="trunkfes_report_")
    out = os.path.join(folder, "results")
    subprocess.run([CLI, "study", os.path.join(SOURCE, "studies", "reference.toml"), "-o", out, "--threads", "2"],
                   check=True, stdout=subprocess.DEVNULL)
    yield out
    shutil.rmtree(folder)


@pytest.fixture(scope="module")
def page(results):
    options = webdriver.ChromeOptions()
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,2400",
              "--allow-file-access-from-files=false"]:
        options.add_argument(a)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    driver.get("file://" + os.path.join(results, "index.html"))
    WebDriverWait(driver, 60).until(lambda d: d.execute_script(
        "const gd = document.getElementById('map'); return gd && gd._fullData && gd._fullData.length > 0;"))
    yield driver
    driver.quit()


def case_rows(results, case_id):
    with open(os.path.join(results, "case_%02d.csv" % case_id), newline="") as f:
        return list(csv.DictReader(f))


def row_at(rows, pitch, roll):
    for r in rows:
        if float(r["pitch_deg"]) == pitch and float(r["roll_deg"]) == roll:
            return r
    raise AssertionError("no row at pitch %s roll %s" % (pitch, roll))


def click_posture(driver, case_id, pitch, roll):
    """Chooses the case and clicks (pitch, roll) on its map, as Plotly reports a click on a cell."""
    driver.execute_script(
        "const s = document.getElementById('case-a'); s.value = arguments[0]; s.dispatchEvent(new Event('change'));",
        str(case_id))
    WebDriverWait(driver, 30).until(lambda d: d.execute_script(
        "return document.getElementById('map').layout.title.text.startsWith('Case ' + arguments[0] + ',')", case_id))
    driver.execute_script(
        "document.getElementById('map').emit('plotly_click', {points: [{x: arguments[1], y: arguments[0]}]});",
        pitch, roll)
    WebDriverWait(driver, 30).until(lambda d: d.find_elements(By.CSS_SELECTOR, "#posture h3") and
                                    ("pitch %g deg, roll %g deg" % (pitch, roll)) in
                                    d.find_element(By.CSS_SELECTOR, "#posture h3").text)


def shown_excitations(driver):
    return {e.get_attribute("data-channel"): e.text for e in driver.find_elements(By.CSS_SELECTOR, "#excitations .value")}


def test_sorting_the_case_table(page, results):
    header = page.find_element(By.XPATH, "//table[@id='cases']//th[starts-with(normalize-space(.), 'feasible %')]")
    header.click()
    shown = [float(r.find_elements(By.TAG_NAME, "td")[3].get_attribute("data-value"))
             for r in page.find_elements(By.CSS_SELECTOR, "#cases tbody tr")]
    assert shown == sorted(shown, reverse=True)
    with open(os.path.join(results, "summary.csv"), newline="") as f:
        best = max(csv.DictReader(f), key=lambda r: float(r["feasible_percent_of_case1"]))
    first = page.find_element(By.CSS_SELECTOR, "#cases tbody tr").get_attribute("data-case")
    assert float(row_at_case(results, first)["feasible_percent_of_case1"]) == float(best["feasible_percent_of_case1"])
    header.click()  # again: the other way round
    shown = [float(r.find_elements(By.TAG_NAME, "td")[3].get_attribute("data-value"))
             for r in page.find_elements(By.CSS_SELECTOR, "#cases tbody tr")]
    assert shown == sorted(shown)
    # Every row links its table, .sto files and figures, and each link's file exists.
    for tr in page.find_elements(By.CSS_SELECTOR, "#cases tbody tr"):
        files = [a.get_attribute("href") for a in tr.find_elements(By.CSS_SELECTOR, "td.files a")]
        files = [os.path.basename(h[len("file://"):]) for h in files if "#" not in h]
        stem = "case_%02d" % int(tr.get_attribute("data-case"))
        expected = {stem + ".csv", stem + "_excitations.sto", stem + "_forces.sto", "feasible_%s.png" % stem,
                    "load_%s.png" % stem}
        if os.path.exists(os.path.join(results, stem + "_controls.sto")):
            expected.add(stem + "_controls.sto")
        assert set(files) == expected, stem


def row_at_case(results, case_id):
    with open(os.path.join(results, "summary.csv"), newline="") as f:
        return next(r for r in csv.DictReader(f) if r["case"] == str(case_id))


def four_digits(text):
    """A CSV value as the page shows it: 4 significant digits, 10^4 or more whole, below 1e-9 as 0."""
    if text == "":
        return ""
    v = float(text)
    if abs(v) < 1e-9:
        return "0"
    if abs(v) >= 1e4:
        return str(round(v))
    x = float("%.4g" % v)
    text = repr(x)
    if "e" in text and abs(x) >= 1e-6:  # JavaScript's String() writes these in full
        text = ("%.10f" % x).rstrip("0")
    return text.removesuffix(".0")


def test_four_digits_is_the_pages_rule():
    assert [four_digits(t) for t in ["0.16912345", "149.9052", "-3.552713678800501e-15", "13844439", "48", "-0.00004"]] == \
        ["0.1691", "149.9", "0", "13844439", "48", "-0.00004"]


def test_clicked_posture_shows_the_case_table_digits(page, results):
    rows = case_rows(results, 8)
    row = row_at(rows, 20.0, 5.0)
    assert row["feasible"] == "1"
    click_posture(page, 8, 20, 5)
    shown = shown_excitations(page)
    expected = {k.split(":", 1)[1]: v for k, v in row.items() if k.startswith("excitation:")}
    assert shown == {k: four_digits(v) for k, v in expected.items()}
    summary = page.find_element(By.ID, "posture-summary").text
    assert four_digits(row["objective"]) in summary and four_digits(row["max_load_N"]) in summary
    required = [td.text for td in page.find_elements(By.CSS_SELECTOR, "#required-moments tbody td:nth-child(2)")]
    assert required == [four_digits(v) for k, v in row.items() if k.startswith("required_moment_Nm:")]
    constraint = [td.text for td in page.find_elements(By.CSS_SELECTOR, "#constraint-moments tbody td:not(.l)")]
    assert constraint == [four_digits(v) for k, v in row.items() if k.startswith("constraint_moment_Nm:")]
    # No 17-digit numbers and no "-0" on the page.
    text = page.find_element(By.ID, "posture").text
    assert not re.search(r"\d{8,}|\d\.\d{6,}", text), text
    assert not re.search(r"(^|[^\d.])-0(\.0*)?($|[^\d.])", text), text
    # The bars plot the same values.
    bars = page.execute_script("return document.getElementById('excitation-bars').data[0].y;")
    assert bars == [float(v) for v in expected.values()]
    forces = page.execute_script("return document.getElementById('force-bars').data[0].y;")
    assert forces == [float(v) for k, v in row.items() if k.startswith("force_N:")]


def test_clicked_posture_shows_its_hand_force_polygon(page, results):
    """A hand-force case's clicked posture draws its sagittal polygon, the vertices of
    hand_force/case_08_sagittal.csv (closed), and the same polygon on the mirrored side."""
    with open(os.path.join(results, "hand_force", "case_08_sagittal.csv"), newline="") as f:
        rows = [r for r in csv.DictReader(f) if float(r["pitch_deg"]) == 20.0 and float(r["roll_deg"]) == 5.0]
    assert len(rows) >= 3
    expected_x = [float(r["forward_N"]) for r in rows] + [float(rows[0]["forward_N"])]
    expected_y = [float(r["up_N"]) for r in rows] + [float(rows[0]["up_N"])]
    for roll in (5, -5):
        click_posture(page, 8, 20, roll)
        WebDriverWait(page, 30).until(lambda d: d.execute_script(
            "const gd = document.getElementById('hand-force-polygon'); return gd && gd.data && gd.data.length > 0;"))
        x = page.execute_script("return document.getElementById('hand-force-polygon').data[0].x;")
        y = page.execute_script("return document.getElementById('hand-force-polygon').data[0].y;")
        assert x == expected_x and y == expected_y, roll
    click_posture(page, 12, 20, 5)  # not a hand-force case: no polygon
    assert not page.find_elements(By.ID, "hand-force-polygon")


def test_mirrored_side_swaps_the_channels(page, results):
    note = page.find_element(By.ID, "mirror-note").text
    assert "left/right symmetric" in note
    row = row_at(case_rows(results, 8), 20.0, 5.0)
    click_posture(page, 8, 20, -5)
    shown = shown_excitations(page)
    swap = {"r": "l", "l": "r"}
    for channel, value in shown.items():
        stem, side = channel.rsplit("_", 1)
        assert value == four_digits(row["excitation:%s_%s" % (stem, swap[side])]), channel
    required = [td.text for td in page.find_elements(By.CSS_SELECTOR, "#required-moments tbody td:nth-child(2)")]
    own = [float(four_digits(v)) for k, v in row.items() if k.startswith("required_moment_Nm:")]
    assert [float(v) for v in required] == [own[0], own[1], -own[2], -own[3]]


def test_a_posture_the_case_cannot_hold(page, results):
    rows = case_rows(results, 8)
    row = next(r for r in rows if r["feasible"] == "0")
    click_posture(page, 8, float(row["pitch_deg"]), float(row["roll_deg"]))
    assert "Not held" in page.find_element(By.ID, "posture-summary").text
    assert not page.find_elements(By.CSS_SELECTOR, "#excitations .value")


def test_second_case_overlay_and_load_difference(page, results):
    page.execute_script("const s = document.getElementById('case-b'); s.value = '12'; s.dispatchEvent(new Event('change'));")
    page.execute_script("const s = document.getElementById('quantity'); s.value = 'difference'; s.dispatchEvent(new Event('change'));")
    WebDriverWait(page, 30).until(lambda d: d.execute_script(
        "const gd = document.getElementById('map'); return gd.data.some(t => t.type === 'contour') && "
        "gd.layout.title.text.includes('case 12');"))
    a = case_rows(results, 8)
    b = case_rows(results, 12)
    z = page.execute_script("return document.getElementById('map').data[0].z;")
    x = page.execute_script("return document.getElementById('map').data[0].x;")
    y = page.execute_script("return document.getElementById('map').data[0].y;")
    checked = 0
    for ra, rb in zip(a, b):
        i = y.index(float(ra["pitch_deg"]))
        j = x.index(float(ra["roll_deg"]))
        if ra["feasible"] == "1" and rb["feasible"] == "1":
            assert z[i][j] == pytest.approx(float(ra["max_load_N"]) - float(rb["max_load_N"]), abs=1e-9)
            checked += 1
        else:
            assert z[i][j] is None
    assert checked > 100
    # Without the other case, the difference cannot be drawn: the map falls back to the load.
    page.execute_script("const s = document.getElementById('case-b'); s.value = ''; s.dispatchEvent(new Event('change'));")
    assert page.execute_script("return document.getElementById('quantity').value;") == "load"


def test_goal_chart_orders_by_the_goal(page, results):
    with open(os.path.join(results, "summary.csv"), newline="") as f:
        summary = list(csv.DictReader(f))
    page.execute_script("const s = document.getElementById('goal'); s.value = 'load_at_nominal_N'; s.dispatchEvent(new Event('change'));")
    order = [int(v) for v in page.find_element(By.ID, "goal-chart").get_attribute("data-order").split(",")]
    held = sorted((r for r in summary if r["nominal_feasible"] == "1"),
                  key=lambda r: (-float(r["load_at_nominal_N"]), int(r["case"])))
    assert order[:len(held)] == [int(r["case"]) for r in held]


def test_no_console_errors_and_a_screenshot(page):
    click_posture(page, 8, 20, 5)
    severe = [entry for entry in page.get_log("browser") if entry["level"] == "SEVERE"]
    assert severe == []
    if SCREENSHOT:  # case 8's load map with case 12's boundary, and a posture's values
        page.execute_script("const s = document.getElementById('case-b'); s.value = '12'; s.dispatchEvent(new Event('change'));")
        WebDriverWait(page, 30).until(lambda d: d.execute_script(
            "return document.getElementById('map').data.some(t => t.type === 'contour');"))
        page.execute_script("document.getElementById('explore').scrollIntoView();")
        page.save_screenshot(SCREENSHOT)
        assert os.path.getsize(SCREENSHOT) > 10000


def test_every_page_fits_a_1024_px_window():
    # The study page with its select and robustness sections, and those commands' own pages: no
    # figure or table widens a page past a 1024 px window.
    folder = tempfile.mkdtemp(prefix="trunkfes_report_width_")
    out = os.path.join(folder, "results")
    subprocess.run([CLI, "study", os.path.join(SOURCE, "tests", "data", "select_coarse.toml"), "--select",
                    "--robustness", "--quiet", "-o", out, "--threads", "2"], check=True, stdout=subprocess.DEVNULL)
    options = webdriver.ChromeOptions()
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1024,900"]:
        options.add_argument(a)
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    try:
        for page in ["index.html", "select/index.html", "robustness/index.html"]:
            driver.get("file://" + os.path.join(out, page))
            WebDriverWait(driver, 60).until(lambda d: d.execute_script(
                "return [...document.images].every(i => i.complete);"))
            wide = driver.execute_script("""
                const cw = document.documentElement.clientWidth, out = [];
                for (const e of document.querySelectorAll('body *')) {
                  const r = e.getBoundingClientRect();
                  if (r.right > cw + 1) out.push(e.tagName + ' ' + (e.getAttribute('src') || e.id || '') + ' ' + Math.round(r.right));
                }
                return out;""")
            assert wide == [], (page, wide)
            assert driver.execute_script("return document.documentElement.scrollWidth <= document.documentElement.clientWidth")
    finally:
        driver.quit()
        shutil.rmtree(folder)
