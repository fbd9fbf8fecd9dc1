"""The Pareto explorer in a real browser: Debian's chromium, headless, through selenium and
the system's chromedriver, on pages of the session's small NSGA-II run opened from
``file://``. Counts are made in the rendered SVG, clicks are pointer clicks at a drawn
point's position. Skips, saying why, where no browser is installed (``.ci/run`` installs
``chromium`` and ``chromium-driver``)."""

import csv
import shutil
import time
from pathlib import Path

import h5py
import pytest
import real_runs

from fowt_mdo.study import explorer, explorer_data, report

selenium = pytest.importorskip("selenium", reason="selenium is not installed (the test extra)")
from selenium import webdriver  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = "/usr/bin/chromedriver" if Path("/usr/bin/chromedriver").exists() else shutil.which(
    "chromedriver")
if not (CHROMIUM and DRIVER):
    pytest.skip("no chromium and chromedriver on this machine (Debian: apt-get install chromium "
                "chromium-driver)", allow_module_level=True)
FLAGS = ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1400,1000",
         "--enable-unsafe-swiftshader", "--use-angle=swiftshader")  # WebGL for the 3-D view
FRONT_POINTS = "#view-{i} .scatterlayer .trace.tracefront0 .point"


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in FLAGS:
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    downloads = tmp_path_factory.mktemp("downloads")
    driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": str(downloads)})
    driver.downloads = downloads
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A copy of the session's reference run folder (its record, pareto.csv, explorer.html)."""
    ref = real_runs.reference()
    assert ref.code == 0, ref.stderr
    folder = tmp_path_factory.mktemp("explorer") / "run"
    shutil.copytree(ref.run_dir, folder)
    return folder


def open_page(driver, path, timeout=90.0) -> str:
    """Load ``path`` from file:// and wait for the page to finish drawing; its ready state."""
    driver.get_log("browser")  # forget what earlier pages logged
    driver.get(Path(path).resolve().as_uri())
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        state = driver.execute_script("return document.body.dataset.ready || ''")
        if state:
            return state
        time.sleep(0.1)
    raise AssertionError(f"{path} did not finish drawing in {timeout} s")


def severe(driver) -> list:
    return [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def csv_rows(path) -> dict:
    """pareto.csv by case id: column -> float (Python's exact parse of the text)."""
    with open(path, newline="") as fh:
        return {int(r["case_id"]): {k: float(v) for k, v in r.items()} for r in csv.DictReader(fh)}


def centre_in(driver, element, container):
    """The centre of ``element`` relative to the centre of ``container`` [CSS px]."""
    return driver.execute_script(
        "const a = arguments[0].getBoundingClientRect(), b = arguments[1].getBoundingClientRect();"
        "return [a.x + a.width / 2 - b.x - b.width / 2, a.y + a.height / 2 - b.y - b.height / 2];",
        element, container)


def wait_for(driver, script, timeout=20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = driver.execute_script(script)
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for: {script}")


def test_the_page_loads_from_disk_and_draws_every_front_point(browser, run_dir):
    assert open_page(browser, run_dir / "explorer.html") == "1"
    assert severe(browser) == []
    rows = csv_rows(run_dir / "pareto.csv")
    for i in range(3):  # the three 2-D views, counted in the SVG plotly drew
        assert len(browser.find_elements(By.CSS_SELECTOR, FRONT_POINTS.format(i=i))) == len(rows)
    assert browser.find_element(By.ID, "count-front").get_attribute("data-n") == str(len(rows))
    assert len(browser.find_elements(By.CSS_SELECTOR, "#front-table tbody tr")) == len(rows)


def test_a_pointer_click_on_a_point_opens_that_designs_card(browser, run_dir):
    open_page(browser, run_dir / "explorer.html")
    rows = csv_rows(run_dir / "pareto.csv")
    view = browser.find_element(By.ID, "view-0")
    point = browser.find_elements(By.CSS_SELECTOR, FRONT_POINTS.format(i=0))[-1]
    dx, dy = centre_in(browser, point, view)
    ActionChains(browser).move_to_element_with_offset(view, round(dx), round(dy)).pause(0.4) \
        .perform()
    hover = wait_for(browser, "const h = document.querySelector('#view-0 .hoverlayer .hovertext');"
                              "return h && h.textContent;")
    ActionChains(browser).click().perform()
    case = int(wait_for(browser, "const c = document.getElementById('card');"
                                 "return !c.hidden && c.dataset.caseId;"))
    assert f"case {case}" in hover and case in rows
    shown = {td.get_attribute("data-col"): td.get_attribute("data-value") for td in
             browser.find_elements(By.CSS_SELECTOR, "#card-values td[data-col]")}
    for col, value in rows[case].items():
        assert float(shown[col]) == value, col  # the CSV's row, to the last digit
    x, y = report.VIEWS["pareto_acc_vs_tension.png"]
    at = browser.execute_script(  # where the card's design is drawn, from plotly's own axes
        "const gd = document.getElementById('view-0'), l = gd._fullLayout, b = gd.getBoundingClientRect();"
        "return [l.xaxis._offset + l.xaxis.l2p(arguments[0]) - b.width / 2,"
        "        l.yaxis._offset + l.yaxis.l2p(arguments[1]) - b.height / 2];",
        float(shown[x]), float(shown[y]))
    assert abs(at[0] - dx) < 2.0 and abs(at[1] - dy) < 2.0
    binding = browser.find_element(By.ID, "card-margins").get_attribute("data-binding")
    assert binding in [c.removeprefix("margin_") for c in explorer._MARGINS]
    assert browser.find_elements(By.CSS_SELECTOR, "#card-sketch .scatterlayer .trace")  # drawn
    assert "Time-domain check" in browser.find_element(By.ID, "card-td").text
    assert severe(browser) == []


def test_a_slider_hides_the_points_beyond_it(browser, run_dir):
    open_page(browser, run_dir / "explorer.html")
    rows = csv_rows(run_dir / "pareto.csv")
    acc = sorted(r[report.ACC] for r in rows.values())
    slider = browser.find_element(By.ID, f"slider-{report.ACC}-hi")
    lo, hi = (float(slider.get_attribute(k)) for k in ("data-min", "data-max"))
    position = int((acc[-1] - lo) / (hi - lo) * 1000) - 1  # just below the front's worst
    browser.execute_script("arguments[0].value = arguments[1];"
                           "arguments[0].dispatchEvent(new Event('input'));", slider, position)
    threshold = float(slider.get_attribute("data-value"))
    expected = sum(a <= threshold for a in acc)
    assert 0 < expected < len(acc)
    for i in range(3):
        assert len(browser.find_elements(By.CSS_SELECTOR, FRONT_POINTS.format(i=i))) == expected
    assert browser.find_element(By.ID, "count-front").get_attribute("data-n") == str(expected)
    browser.find_element(By.ID, "reset").click()
    assert len(browser.find_elements(By.CSS_SELECTOR, FRONT_POINTS.format(i=0))) == len(acc)


def test_the_table_sorts_and_downloads_the_visible_front(browser, run_dir):
    open_page(browser, run_dir / "explorer.html")
    rows = csv_rows(run_dir / "pareto.csv")
    browser.find_element(By.CSS_SELECTOR, f"#front-table th[data-key='{report.TENSION}']").click()
    browser.find_element(By.ID, "download").click()
    path = browser.downloads / "e2e_slack_front.csv"  # the page's title: the problem's name
    deadline = time.monotonic() + 20
    while not path.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    with open(path, newline="") as fh:
        got = list(csv.DictReader(fh))
    assert [int(r["case_id"]) for r in got] == sorted(rows, key=lambda c: rows[c][report.TENSION])
    for r in got:
        for col, value in rows[int(r["case_id"])].items():
            assert float(r[col]) == value
        assert r["binding"]


def test_a_record_without_card_data_gives_cards_that_say_so(browser, run_dir, tmp_path):
    old = tmp_path / "old"
    shutil.copytree(run_dir, old)
    with h5py.File(old / "record.h5", "r+") as f:
        del f[explorer_data.GROUP]
    explorer.write_explorer(old)
    open_page(browser, old / "explorer.html")
    view = browser.find_element(By.ID, "view-0")
    point = browser.find_elements(By.CSS_SELECTOR, FRONT_POINTS.format(i=0))[0]
    dx, dy = centre_in(browser, point, view)
    ActionChains(browser).move_to_element_with_offset(view, round(dx), round(dy)).pause(0.3) \
        .click().perform()
    wait_for(browser, "return !document.getElementById('card').hidden;")
    assert "Card data missing" in browser.find_element(By.ID, "card-sketch").text
    assert severe(browser) == []


def test_a_run_with_nothing_acceptable_says_so_instead_of_empty_axes(browser, tmp_path, capsys):
    from test_newcomer import NOTHING_ACCEPTABLE

    from fowt_mdo import cli

    script = tmp_path / "nothing.py"
    script.write_text(NOTHING_ACCEPTABLE)
    assert cli.main([str(script), "--run-dir", str(tmp_path / "run")]) == 0
    capsys.readouterr()
    assert open_page(browser, tmp_path / "run" / "explorer.html") == "nothing"
    status = browser.find_element(By.ID, "status").text
    assert report.NOTHING in status and "designs)" in status  # and why they failed
    assert not browser.find_element(By.ID, "main").is_displayed()
    assert browser.find_elements(By.CSS_SELECTOR, ".main-svg") == []
    assert severe(browser) == []
