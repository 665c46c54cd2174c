"""The viewer in a real browser: headless Chromium driven by Playwright.

The page must load without a console message of level error or warning and without a
page error; moving the slider (keyboard and value) must put the own vessel and every
obstacle where trace.csv / run.npz have them at that instant; the screenshot must show
the map (land, water, the track). Skipped only where no Chromium exists (the reason
says where it was looked for); `.ci/run` installs Debian's chromium where it is missing.
"""

from __future__ import annotations

import io
import shutil

import numpy as np
import pytest

from usvplan.view.html import write_view
from usvplan.view.rundata import load_run

playwright = pytest.importorskip("playwright.sync_api", reason="playwright: the test extra")

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]  # fmt: skip

pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH (Debian: apt-get install chromium)"
)


@pytest.fixture(scope="module")
def browser():
    with playwright.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _open(browser, page_path):
    page = browser.new_page(viewport={"width": 1200, "height": 800})
    messages = []
    page.on("console", lambda m: messages.append(f"{m.type}: {m.text}"))
    page.on("pageerror", lambda e: messages.append(f"pageerror: {e}"))
    page.goto(page_path.as_uri())
    page.wait_for_selector("body[data-ready='1']", timeout=60_000)
    return page, messages


def _own_at(page):
    return np.array(page.evaluate("window.usvView.state().own"))


@pytest.mark.parametrize("geo", [False, True], ids=["metres", "latlon"])
def test_slider_moves_the_vessel_along_the_trace(
    browser, harbour_run, harbour_geo_run, geo, tmp_path
):
    folder = harbour_geo_run if geo else harbour_run
    (view,) = write_view(folder, tmp_path / "view.html")
    run = load_run(folder)
    page, messages = _open(browser, view)
    rows = np.array(page.evaluate("window.usvView.doc.rows"))
    n = len(rows)
    assert n == len(run.trace["t"])  # a short run: every sample is a frame

    def expected(i):
        k = rows[i]
        x, y = run.trace["x"][k], run.trace["y"][k]
        obs = run.obstacle_tracks[k]
        if not geo:
            return np.array([y, x]), obs[:, ::-1]
        lat, lon = run.frame.to_geodetic(np.r_[x, obs[:, 0]], np.r_[y, obs[:, 1]])
        both = np.column_stack([lat, lon])
        return both[0], both[1:]

    tol = 1e-7 if geo else 1e-3
    slider = page.locator("#slider")
    for i in (n // 3, n - 1, 0, (2 * n) // 3):
        slider.fill(str(i))  # sets the value and fires "input", as a drag does
        state = page.evaluate("window.usvView.state()")
        assert state["frame"] == i
        assert state["t"] == pytest.approx(run.trace["t"][rows[i]], abs=1e-3)
        own, obs = expected(i)
        np.testing.assert_allclose(state["own"], own, atol=tol)
        np.testing.assert_allclose(state["obstacles"], obs, atol=tol)
    slider.focus()
    page.keyboard.press("ArrowRight")  # one frame on, from the keyboard
    assert page.evaluate("window.usvView.state().frame") == (2 * n) // 3 + 1
    np.testing.assert_allclose(_own_at(page), expected((2 * n) // 3 + 1)[0], atol=tol)
    clock = page.locator("#clock").inner_text()
    assert clock.startswith(f"t = {run.trace['t'][rows[(2 * n) // 3 + 1]]:.1f} s")
    assert messages == []


def test_screenshot_shows_the_map_and_play_runs_to_the_end(browser, harbour_run, tmp_path):
    from PIL import Image

    (view,) = write_view(harbour_run, tmp_path / "view.html")
    page, messages = _open(browser, view)
    page.locator("#slider").fill("300")
    shot = np.asarray(Image.open(io.BytesIO(page.locator("#map").screenshot())).convert("RGB"))
    colours = shot.reshape(-1, 3).astype(int)
    land = np.all(np.abs(colours - (135, 128, 115)) < 14, axis=1).mean()  # the pier
    water = np.all(np.abs(colours - (220, 238, 250)) < 6, axis=1).mean()
    red = ((colours[:, 0] > 180) & (colours[:, 1] < 90) & (colours[:, 2] < 90)).mean()
    # the pier is 6 x 3 of the 31 x 16 cells, the map fills most of the view
    assert 0.01 < land < 0.1, land
    assert water > 0.5, water
    assert red > 0.0005, red  # the driven track and the own vessel
    n = page.evaluate("window.usvView.nFrames")
    page.locator("#slider").fill(str(n - 40))  # the last 40 frames: 4 s of the run's 78 s
    page.locator("#rate").select_option("4")
    page.locator("#play").click()
    # the whole run plays in about 40 s / 4, the last 40 frames in 0.5 s
    page.wait_for_function(
        "window.usvView.state().frame === window.usvView.nFrames - 1", timeout=60_000
    )
    assert page.locator("#play").inner_text().endswith("play")  # stopped at the end
    assert messages == []


def test_folder_without_run_arrays(browser, harbour_run, tmp_path):
    for name in ("trace.csv", "summary.json"):  # as an older version wrote it
        (tmp_path / name).write_bytes((harbour_run / name).read_bytes())
    (view,) = write_view(tmp_path)
    page, messages = _open(browser, view)
    assert "not in this folder: run.npz" in page.locator("#note").inner_text()
    assert page.evaluate("window.usvView.state().obstacles") == []
    assert messages == []


def test_route_page_in_the_browser(browser, tmp_path):
    import json

    route = tmp_path / "r.geojson"
    coords = [[-122.42, 37.80], [-122.41, 37.805], [-122.40, 37.81]]
    route.write_text(json.dumps({"type": "LineString", "coordinates": coords}))
    (view,) = write_view(route)
    page, messages = _open(browser, view)
    assert page.evaluate("window.usvView.nFrames") == 0
    assert page.evaluate("window.usvView.doc.paths[0].points.length") == 3
    assert messages == []
