"""One self-contained HTML file per run: ``usvplan view``.

The page inlines everything it needs — Leaflet 1.9.4 (BSD-2-Clause, vendored in
``usvplan/view/_assets`` with its licence), the viewer's script and style, the run's
data as JSON and the map as a PNG image layer — so it opens from disk with no server
and no network. An online tile layer (``tiles=URL``) is the only thing that reaches
out, and only when asked for.

Three sources (:func:`write_view`):

* a run folder of ``usvplan simulate`` (``trace.csv``, ``summary.json``, ``run.npz``):
  the replay with a time slider;
* a route file (``.gpx`` or ``.geojson``, e.g. ``usvplan plan --export``): the route
  on a latitude/longitude map;
* a folder of run folders (a batch): every run's ``view.html`` written in its folder
  and an ``index.html`` listing the runs with links.
"""

from __future__ import annotations

import html
import json
import os
from importlib import resources
from pathlib import Path
from typing import Any

from usvplan._atomic import atomic_write_text
from usvplan.errors import UsvplanError

__all__ = ["page", "route_document", "write_view"]

_ROUTE_SUFFIXES = (".gpx", ".geojson", ".json")


def _asset(name: str) -> str:
    return (resources.files("usvplan.view") / "_assets" / name).read_text(encoding="utf-8")


def _script_safe(text: str) -> str:
    """Text that cannot close the ``<script>`` element it is inlined in."""
    return text.replace("</", "<\\/")


def page(document: dict[str, Any]) -> str:
    """The HTML page of a viewer document (:func:`usvplan.view.document.run_document`)."""
    leaflet = _asset("leaflet.js").replace("//# sourceMappingURL=leaflet.js.map", "")
    data = json.dumps(document, allow_nan=False, separators=(",", ":"))
    title = html.escape(str(document.get("title", "usvplan run")))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title} - usvplan view</title>
<!-- Leaflet 1.9.4 (c) 2010-2023 Vladimir Agafonkin, (c) 2010-2011 CloudMade, BSD-2-Clause -->
<style>{_asset("leaflet.css")}</style>
<style>{_asset("viewer.css")}</style>
</head><body>
<div id="map"></div>
<aside id="panel">
<h1 id="title"></h1><span id="outcome" class="outcome"></span>
<div id="controls">
<button id="play" type="button">&#9654; play</button>
<label>speed <select id="rate"></select></label>
<input id="slider" type="range" min="0" max="0" step="1" value="0" aria-label="time">
<div id="clock"></div><div id="where"></div><div id="cursor"></div><div id="note"></div>
</div>
<h2>Summary</h2><table id="summary"></table>
<h2>Layers</h2><div id="layers"></div>
<h2>Events and encounters</h2><ul id="events"></ul>
</aside>
<script id="usv-data" type="application/json">{_script_safe(data)}</script>
<script>{_script_safe(leaflet)}</script>
<script>{_script_safe(_asset("viewer.js"))}</script>
</body></html>
"""


def _read_route(path: Path) -> list[list[float]]:
    """``[[lat, lon], ...]`` [deg] of a GPX route/track or a GeoJSON (Multi)LineString."""
    text = path.read_text(encoding="utf-8", errors="replace")
    if path.suffix.lower() == ".gpx":
        import gpxpy

        try:
            gpx = gpxpy.parse(text)
        except Exception as exc:  # gpxpy raises its own exception types
            raise UsvplanError(f"{path}: not a GPX file ({exc})") from None
        pts = [[p.latitude, p.longitude] for r in gpx.routes for p in r.points]
        pts += [[p.latitude, p.longitude] for t in gpx.tracks for s in t.segments for p in s.points]
        pts += [[p.latitude, p.longitude] for p in gpx.waypoints] if not pts else []
        return pts
    try:
        data = json.loads(text)
    except ValueError as exc:
        raise UsvplanError(f"{path}: not GeoJSON ({exc})") from None
    features = data.get("features", [data]) if isinstance(data, dict) else []
    out: list[list[float]] = []
    for feature in features:
        geom = feature.get("geometry", feature) if isinstance(feature, dict) else {}
        kind, coords = geom.get("type"), geom.get("coordinates") or []
        lines = [coords] if kind == "LineString" else coords if kind == "MultiLineString" else []
        for line in lines:
            out += [[float(c[1]), float(c[0])] for c in line]
    return out


def route_document(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The viewer document of a route file (``.gpx``, ``.geojson``): no time axis."""
    path = Path(path)
    pts = _read_route(path)
    if len(pts) < 2:
        raise UsvplanError(f"{path}: no route with two or more points")
    return {
        "mode": "geo", "title": path.name, "summary": {"waypoints": len(pts)},
        "times": [], "rows": [], "own": {"pos": [], "heading": [], "speed": [], "radius": 0,
                                         "length": 0, "beam": 0},
        "track": [], "track_times": [], "obstacles": [], "events": [], "cpa": [],
        "paths": [{"label": "route", "points": pts}], "encounters": [], "colregs": False,
        "start": pts[0], "goal": pts[-1], "goal_tolerance": 0, "map": None, "limits": {},
        "missing": [],
    }  # fmt: skip


def _run_folders(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_dir() and (p / "summary.json").is_file())


def _index_page(index: Path, runs: list[tuple[Path, dict[str, Any]]]) -> str:
    rows = []
    for sub, s in runs:

        def cell(key: str, s: dict[str, Any] = s) -> str:
            v = s.get(key)
            return html.escape(f"{v:.3f}" if isinstance(v, float) else str(v))

        link = html.escape(Path(os.path.relpath(sub / "view.html", index.parent)).as_posix())
        rows.append(
            f'<tr><td><a href="{link}">{html.escape(sub.name)}</a></td><td>{cell("outcome")}</td>'
            f"<td>{cell('time_s')}</td><td>{cell('min_dist_static_m')}</td>"
            f"<td>{cell('min_dist_moving_m')}</td><td>{cell('replans')}</td></tr>"
        )
    folder = index.parent
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(folder.name)} - usvplan runs</title><style>"
        "body{font:14px system-ui,sans-serif;margin:20px}td,th{padding:2px 10px;"
        "text-align:right}td:first-child,th:first-child{text-align:left}</style></head><body>"
        f"<h1>{html.escape(folder.name)}: {len(runs)} runs</h1><table><tr><th>run</th>"
        "<th>outcome</th><th>time [s]</th><th>min gap static [m]</th>"
        "<th>min gap moving [m]</th><th>replans</th></tr>"
        + "".join(rows)
        + "</table></body></html>\n"
    )


def write_view(
    source: str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    *,
    tiles: str | None = None,
) -> list[Path]:
    """Write the viewer of ``source`` (run folder, route file or folder of runs).

    Parameters
    ----------
    source : path
        A ``usvplan simulate`` folder, a ``.gpx``/``.geojson`` route, or a folder whose
        sub-folders are runs.
    out : path, optional
        The HTML file (default ``view.html`` in the run folder, the route's name with
        ``.html``, or ``index.html`` in the folder of runs).
    tiles : str, optional
        URL template of an online tile layer (``https://.../{z}/{x}/{y}.png``) drawn
        under a geo run; the page then needs the network for it.

    Returns
    -------
    list of Path
        The files written (the page first).

    Raises
    ------
    UsvplanError
        ``source`` is none of the three.
    """
    from usvplan.view.document import run_document
    from usvplan.view.rundata import load_run

    source = Path(source)
    extra = {"tiles": tiles} if tiles else {}
    if source.is_file() and source.suffix.lower() in _ROUTE_SUFFIXES:
        target = Path(out) if out else source.with_suffix(".html")
        atomic_write_text(target, page({**route_document(source), **extra}))
        return [target]
    if not source.is_dir():
        raise UsvplanError(f"{source}: not a run folder, a folder of runs or a .gpx/.geojson route")
    if (source / "trace.csv").is_file():
        target = Path(out) if out else source / "view.html"
        atomic_write_text(target, page({**run_document(load_run(source)), **extra}))
        return [target]
    subs = _run_folders(source)
    if not subs:
        raise UsvplanError(f"{source}: no trace.csv and no sub-folder with a summary.json")
    written, runs = [], []
    for sub in subs:
        run = load_run(sub)
        atomic_write_text(sub / "view.html", page({**run_document(run), **extra}))
        written.append(sub / "view.html")
        runs.append((sub, run.summary))
    index = Path(out) if out else source / "index.html"
    atomic_write_text(index, _index_page(index, runs))
    return [index, *written]
