"""The viewer's page: file size and time to open in headless Chromium, against a blank page.

For each run folder given (default: the paper's dynamic case, run here with `usvplan
simulate scenarios/paper_dynamic.yaml`, and an SF Bay AIS run if a folder of
`examples/sf_bay_traffic.py` is given), writes ``view.html`` and opens it ``--rounds``
times in one headless Chromium (Debian's, through Playwright), interleaved with a blank
page (the floor: what opening any file costs). The time is the page's own
``performance.now()`` when the viewer has drawn its first frame (since navigation
start), and the wall time from ``goto`` to that point. Prints the sizes, the medians
and the best of each (targets: under 5 MB and 2 s).

Run::

    python benchmarks/viewer_load.py --rounds 7 [--paper DIR] [--run results/sf_bay]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

from usvplan.view.html import write_view

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]  # fmt: skip
ROOT = Path(__file__).resolve().parent.parent


def paper_run(folder: Path) -> Path:
    if not (folder / "run.npz").is_file():
        cmd = [
            "usvplan",
            "simulate",
            str(ROOT / "scenarios/paper_dynamic.yaml"),
            "--out",
            str(folder),
        ]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return folder


def open_once(browser, url: str, viewer: bool) -> tuple[float, float]:
    page = browser.new_page(viewport={"width": 1400, "height": 850})
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    t0 = time.perf_counter()
    page.goto(url)
    if viewer:
        page.wait_for_selector("body[data-ready='1']")
        inner = page.evaluate("window.usvView.readyMs") / 1000.0
    else:
        inner = page.evaluate("performance.now()") / 1000.0
    wall = time.perf_counter() - t0
    page.close()
    if errors:
        raise SystemExit(f"console errors in {url}: {errors}")
    return inner, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--run", type=Path, action="append", default=[], help="run folder")
    parser.add_argument("--paper", type=Path, help="a run folder of the paper case (else run it)")
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp())
    runs = [paper_run(args.paper or work / "paper_dynamic"), *args.run]
    blank = work / "blank.html"
    blank.write_text("<!DOCTYPE html><html><body>blank</body></html>")
    pages = {}
    for run in runs:
        (page,) = write_view(run, work / f"{run.name}.html")
        pages[run.name] = page
        print(f"{run.name}: {page.stat().st_size / 1e6:.2f} MB", flush=True)
    times = {name: [] for name in [*pages, "blank"]}
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=args.chromium, args=ARGS)
        open_once(browser, blank.as_uri(), False)  # warm the browser
        for _ in range(args.rounds):
            for name, page in pages.items():
                times[name].append(open_once(browser, page.as_uri(), True))
            times["blank"].append(open_once(browser, blank.as_uri(), False))
        browser.close()
    floor = statistics.median(w for _, w in times["blank"])
    for name, samples in times.items():
        inner = statistics.median(s[0] for s in samples)
        wall = statistics.median(s[1] for s in samples)
        best = min(s[1] for s in samples)
        print(f"{name:>16}: drawn at {inner:.3f} s (median), goto->drawn {wall:.3f} s "
              f"(median, best {best:.3f} s, {wall / floor:.1f}x the blank page)")  # fmt: skip
    print(f"python {sys.version.split()[0]}, {args.rounds} rounds")


if __name__ == "__main__":
    main()
