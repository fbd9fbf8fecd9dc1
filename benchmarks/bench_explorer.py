"""The Pareto explorer's page: size and build time, for the slack 10 m run and a 10^5-case sweep.

::

    python benchmarks/bench_explorer.py [--slack-dir DIR] [--sweep-dir DIR] [--repeats 3]
                                        [--screenshot docs/explorer_slack_10m.png]
                                        [--out benchmarks/results_explorer.md]

Without ``--slack-dir`` it runs ``run_problem problems/slack_10m.py`` (NSGA-II, 6000
evaluations) into a temporary folder; without ``--sweep-dir``, ``run_problem
problems/tlp_10m.py --sweep --volumes 387`` (37 radii x 387 volumes x 7 pretension levels =
100 233 designs, a real sweep, ~5 min on two cores). For each record it measures

- the end-of-run step (:func:`fowt_mdo.study.explorer_data.record_card_data`: the front's
  and the named designs' cards evaluated and written into ``record.h5``), on a copy of the
  record without its cards;
- the page's build from the record (:func:`fowt_mdo.study.explorer.write_explorer`), the
  median of ``--repeats``, and its size;
- where chromium and chromedriver are installed, the time the page takes to load and draw
  in headless chromium (from ``file://`` to the page's ready mark).

``--screenshot PATH`` saves the slack 10 m page, the card of its knee design open (the
front design nearest the ideal point in objectives scaled to the front's ranges), as a PNG.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from fowt_mdo.recorders import read_run
from fowt_mdo.study import explorer, explorer_data, report

REPO = Path(__file__).resolve().parents[1]
RUN_PROBLEM = Path(sys.executable).with_name("run_problem")


def make_run(args, folder: Path) -> Path:
    """``run_problem args --run-dir folder``; return the folder."""
    subprocess.run([str(RUN_PROBLEM), *args, "--run-dir", str(folder)], check=True,
                   stdout=subprocess.DEVNULL)
    return folder


def measure(run_dir: Path, repeats: int) -> dict:
    """Card step, page build (median of ``repeats``) and page size of one run folder."""
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "record.h5"
        shutil.copy(run_dir / "record.h5", copy)
        with h5py.File(copy, "r+") as f:
            f.pop(explorer_data.GROUP, None)
        t0 = time.perf_counter()
        explorer_data.record_card_data(copy)
        cards = time.perf_counter() - t0
    builds = [explorer.write_explorer(run_dir) for _ in range(repeats)]
    run = read_run(run_dir / "record.h5")
    return {"cases": len(run.cases), "acceptable": int(run.cases["acceptable"].sum()),
            "front": len(run.pareto), "cards_s": cards,
            "build_s": statistics.median(b["seconds"] for b in builds),
            "mb": builds[-1]["bytes"] / 1e6, "page": builds[-1]["path"]}


def browser():
    """Headless chromium through the system's chromedriver, or None without them."""
    chromium, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if not (chromium and driver):
        return None
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    for flag in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                 "--window-size=1400,1900", "--enable-unsafe-swiftshader",
                 "--use-angle=swiftshader", "--hide-scrollbars"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(driver), options=options)


def load_seconds(driver, page: Path) -> float:
    t0 = time.perf_counter()
    driver.get(page.resolve().as_uri())
    while not driver.execute_script("return document.body.dataset.ready || ''"):
        time.sleep(0.05)
    return time.perf_counter() - t0


def knee(table: pd.DataFrame) -> int:
    """Row of the front nearest the ideal point, objectives scaled to the front's ranges."""
    obj = table[[report.ACC, report.DISP, report.TENSION]].to_numpy(float)
    span = np.where(np.ptp(obj, axis=0) > 0, np.ptp(obj, axis=0), 1.0)
    return int(np.argmin(np.linalg.norm((obj - obj.min(axis=0)) / span, axis=1)))


def screenshot(driver, run_dir: Path, path: Path) -> int:
    """The page with its knee design's card open, as a PNG at ``path``; its size [bytes]."""
    from PIL import Image
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    load_seconds(driver, run_dir / "explorer.html")
    row = knee(pd.read_csv(run_dir / "pareto.csv"))
    view = driver.find_element(By.ID, "view-0")
    point = driver.find_elements(By.CSS_SELECTOR, "#view-0 .tracefront0 .point")[row]
    dx, dy = driver.execute_script(
        "const a = arguments[0].getBoundingClientRect(), b = arguments[1].getBoundingClientRect();"
        "return [a.x + a.width / 2 - b.x - b.width / 2, a.y + a.height / 2 - b.y - b.height / 2];",
        point, view)
    ActionChains(driver).move_to_element_with_offset(view, round(dx), round(dy)).click().perform()
    time.sleep(1.5)
    driver.execute_script("window.scrollTo(0, 0);")
    raw = Path(tempfile.mkstemp(suffix=".png")[1])
    driver.save_screenshot(str(raw))
    image = Image.open(raw).convert("RGB")
    image = image.resize((1100, round(image.height * 1100 / image.width)), Image.LANCZOS)
    image.save(path, optimize=True)
    if path.stat().st_size > 480_000:  # the README's budget: a palette of 256 colours then
        image.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)
    raw.unlink()
    return path.stat().st_size


def write_results(path: Path, rows: dict, command: str) -> None:
    lines = [
        "# Pareto explorer: page size and build time", "",
        f"`{command}`", "",
        "with the two run folders made by `run_problem problems/slack_10m.py` (NSGA-II, "
        "6000 evaluations) and `run_problem problems/tlp_10m.py --sweep --volumes 387` (a "
        "real sweep of 100 233 designs), which the script runs itself when not given them.", "",
        f"Measured {date.today().isoformat()} on the project machine (2 cores shared with "
        f"another engineer's jobs, load average {os.getloadavg()[0]:.1f}: times are noisy). "
        "*Cards*: the end-of-run step (front and named designs evaluated once more, "
        "written into `record.h5`); *build*: "
        "`explorer.html` from the record (`run_problem X --explorer`), median of the repeats; "
        "*load*: headless chromium from `file://` until the page has drawn (plotly.js, "
        "4.8 MB of it, parsed and the four views drawn, the 3-D one in software WebGL).", "",
        "| run | evaluations | acceptable | front | cards [s] | build [s] | page [MB] | load [s] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in rows.items():
        load = f"{r['load_s']:.1f}" if r.get("load_s") is not None else "–"
        lines.append(f"| {name} | {r['cases']} | {r['acceptable']} | {r['front']} | "
                     f"{r['cards_s']:.1f} | {r['build_s']:.2f} | {r['mb']:.1f} | {load} |")
    lines += ["", f"Targets (issue 18): under 10 MB and built in under 10 s for a 10^5-case "
              f"sweep. The page embeds plotly.js (4.8 MB) and the data gzip-compressed; the "
              f"faint background is decimated to at most {explorer.BACKGROUND_MAX} acceptable "
              f"and {explorer.UNACCEPTABLE_MAX} unacceptable designs, the front never.", ""]
    path.write_text("\n".join(lines))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slack-dir", type=Path, help="an existing slack_10m run folder")
    parser.add_argument("--sweep-dir", type=Path, help="an existing 10^5-case sweep folder")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--screenshot", type=Path, help="PNG of the slack 10 m page to write")
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results_explorer.md")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        slack = args.slack_dir or make_run([str(REPO / "problems" / "slack_10m.py")],
                                           Path(tmp) / "slack_10m")
        sweep = args.sweep_dir or make_run([str(REPO / "problems" / "tlp_10m.py"), "--sweep",
                                            "--volumes", "387"], Path(tmp) / "sweep")
        rows = {"slack 10 m, NSGA-II (problems/slack_10m.py)": measure(slack, args.repeats),
                "TLP 10 m sweep, 37 radii x 387 volumes x 7 levels": measure(sweep, args.repeats)}
        driver = browser()
        if driver is not None:
            try:
                for r in rows.values():
                    r["load_s"] = statistics.median(load_seconds(driver, r["page"])
                                                    for _ in range(args.repeats))
                if args.screenshot:
                    size = screenshot(driver, slack, args.screenshot)
                    print(f"wrote {args.screenshot} ({size / 1e3:.0f} kB)")
            finally:
                driver.quit()
    write_results(args.out, rows, "python benchmarks/bench_explorer.py " + " ".join(
        a for a in (argv if argv is not None else sys.argv[1:])))
    for name, r in rows.items():
        print(f"{name}: {r['mb']:.1f} MB, built in {r['build_s']:.2f} s, cards {r['cards_s']:.1f} s"
              + (f", loads in {r['load_s']:.1f} s" if r.get("load_s") is not None else ""))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
