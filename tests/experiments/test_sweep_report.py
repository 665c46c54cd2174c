"""Sweep specs (expansion, ids, limits, overrides) and the results report (Wilson tables)."""

from __future__ import annotations

import json
import math

import pytest
import yaml
from PIL import Image

import usvplan.worlds.io as worlds_io
from usvplan.cli.main import main
from usvplan.errors import ScenarioError
from usvplan.experiments.results_report import (
    latest,
    markdown_table,
    rate_table,
    swept_keys,
    wilson_interval,
    write_report,
)
from usvplan.experiments.sweep import apply_overrides, count_runs, expand, parse_spec
from usvplan.sim.batch import read_results

SCENARIO = """\
map: {rows: ["........", "........", "........"]}
start: [0.5, 1.5, 0]
goal: [GOAL, 1.5]
planner: astar
vehicle: {v_max: 0.5}
time_limit: 40
control_dt: 0.2
meta: {difficulty: DIFFICULTY}
"""


def write_scenario(path, goal_x: float) -> None:
    text = SCENARIO.replace("GOAL", str(goal_x))
    path.write_text(text.replace("DIFFICULTY", "easy" if goal_x < 5 else "hard"))


def test_expansion_is_sources_x_grid_x_cases_x_repetitions_with_stable_ids(tmp_path):
    for x in (3.5, 6.5):
        write_scenario(tmp_path / f"s{x}.yaml", x)
    data = {
        "scenarios": [{"folder": "."}],
        "grid": {"dwa.predict_time": [2.0, 3.0], "planner": ["astar", "theta_star"]},
        "cases": [{}, {"dwa.safety_margin": 0.2}],
        "repetitions": 2,
    }
    spec = parse_spec(data, tmp_path)
    jobs = expand(spec)
    assert count_runs(spec) == len(jobs) == 2 * 4 * 2 * 2
    assert [j.run_id for j in expand(parse_spec(data, tmp_path))] == [j.run_id for j in jobs]
    assert len({j.run_id for j in jobs}) == len(jobs)
    first = jobs[0]
    assert first.run_id == (
        f'{(tmp_path / "s3.5.yaml").resolve()}|dwa.predict_time=2.0,planner="astar"|r0'
    )
    assert first.params == {"dwa.predict_time": 2.0, "planner": "astar"} and first.seed == 0
    assert first.scenario["dwa"] == {"predict_time": 2.0}
    margin = [j for j in jobs if "dwa.safety_margin" in j.params]
    assert len(margin) == 16 and all(j.scenario["dwa"]["safety_margin"] == 0.2 for j in margin)
    assert {j.digest for j in jobs[:16]} == {jobs[0].digest}  # the base file's content


def test_too_large_an_expansion_is_refused_before_anything_is_generated(monkeypatch):
    def never(rng):
        raise AssertionError("generated a world")

    monkeypatch.setitem(worlds_io.GENERATORS, "clutter", never)
    big = {"scenarios": [{"worlds": "clutter", "count": 60_000}], "grid": {"seed": [1, 2]}}
    with pytest.raises(ScenarioError, match=r"120000 runs, at most 100000 \(usvplan.limits"):
        expand(parse_spec(big))
    spec = {"scenarios": [{"worlds": "clutter", "count": 5}], "repetitions": 3, "max_runs": 10}
    with pytest.raises(ScenarioError, match=r"max_runs: the sweep expands to 15 runs, at most 10"):
        expand(parse_spec(spec))


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"scenarios": []}, "scenarios: expected a non-empty list"),
        ({"scenarios": [{"worlds": "forest"}]}, r"scenarios\[0\].worlds: expected one of"),
        ({"scenarios": [{"file": "a.yaml", "seed": 1}]}, r"scenarios\[0\].seed: unknown key"),
        ({"scenarios": [{"worlds": "clutter"}], "grid": {"dwa.dt": 0.1}}, "non-empty list"),
        ({"scenarios": [{"worlds": "clutter"}], "repetitions": 0}, "repetitions: expected"),
        ({"scenarios": [{"worlds": "clutter"}], "sweeps": 1}, "sweeps: unknown key"),
    ],
)
def test_bad_specs_name_the_key(data, message):
    with pytest.raises(ScenarioError, match=message):
        parse_spec(data)


def test_a_bad_override_fails_before_any_run(tmp_path):
    write_scenario(tmp_path / "a.yaml", 3.5)
    spec = parse_spec({"scenarios": [{"file": "a.yaml"}], "grid": {"dwa.horizon": [1]}}, tmp_path)
    with pytest.raises(ScenarioError, match=r"a.yaml with dwa.horizon=1: .*dwa.horizon"):
        expand(spec)
    with pytest.raises(ScenarioError, match="time_limit is not a mapping"):
        apply_overrides({"time_limit": 40}, {"time_limit.x": 1})


def test_generated_worlds_are_the_written_ones():
    (job,) = expand(parse_spec({"scenarios": [{"worlds": "dynamic", "count": 1, "seed": 4}]}))
    written = worlds_io.GENERATORS["dynamic"](__import__("numpy").random.default_rng([4, 0]))
    assert job.run_id == "worlds:dynamic:4:0||r0" and job.seed is None
    assert job.scenario["obstacles"] == written.scenario["obstacles"]
    assert job.meta == {**written.meta, "seed": 4, "index": 0}


def test_the_sweep_command_runs_resumes_and_reports(tmp_path, capsys):
    for x in (3.5, 6.5):
        write_scenario(tmp_path / f"s{x}.yaml", x)
    spec = tmp_path / "sweep.yaml"
    spec.write_text(yaml.safe_dump({"scenarios": [{"folder": "."}], "repetitions": 2,
                                    "grid": {"vehicle.v_max": [0.5, 1.0]}}))  # fmt: skip
    out = tmp_path / "results"
    assert main(["sweep", str(spec), "--out", str(out), "--quiet"]) == 0
    rows = read_results(out)
    assert len(rows) == 8 and sorted({r["seed"] for r in rows}) == [0, 1]
    assert {json.loads(r["params"])["vehicle.v_max"] for r in rows} == {0.5, 1.0}
    for source in {r["source"] for r in rows}:  # twice the speed: there sooner
        t = {json.loads(r["params"])["vehicle.v_max"]: r["time_to_goal_s"]
             for r in rows if r["source"] == source}  # fmt: skip
        assert t[1.0] < t[0.5]
    capsys.readouterr()
    assert main(["sweep", str(spec), "--out", str(out), "--quiet"]) == 0
    assert "resuming: 8 of 8 runs" in capsys.readouterr().err
    assert len(read_results(out)) == 8
    assert main(["report", str(out), "--out", str(tmp_path / "report")]) == 0
    text = (tmp_path / "report" / "report.md").read_text()
    assert "## By vehicle.v_max" in text and "| 0.5 | 4 | 1.000 [0.510, 1.000]" in text
    for name in ("success_by_vehicle.v_max.png", "time_to_goal.png"):
        with Image.open(tmp_path / "report" / name) as im:
            assert im.format == "PNG" and im.size[0] > 300


def wilson_by_hand(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def test_the_tables_match_a_hand_computed_one():
    def row(outcome, t=None, horizon=3.0, difficulty="easy", run="r"):
        return {"run_id": run, "hash": "h", "code_version": "v", "outcome": outcome,
                "difficulty": difficulty, "time_to_goal_s": t,
                "params": json.dumps({"dwa.predict_time": horizon, "planner": "a"})}  # fmt: skip

    rows = [
        row("reached", 10.0, 3.0, run="a"), row("reached", 14.0, 3.0, run="b"),
        row("collision", None, 3.0, run="c"), row("timeout", None, 3.0, "hard", run="d"),
        row("reached", 20.0, 6.0, "hard", run="e"), row("no_path", None, 6.0, "hard", run="f"),
        row("timeout", None, 6.0, "hard", run="g"), row("timeout", None, 6.0, "hard", run="g"),
    ]  # fmt: skip
    rows = latest(rows)  # g was measured twice: counts once
    assert len(rows) == 7 and swept_keys(rows) == ["params.dwa.predict_time"]
    by_horizon = rate_table(rows, "params.dwa.predict_time")
    assert [g["value"] for g in by_horizon] == [3.0, 6.0]
    three, six = by_horizon
    assert (three["runs"], three["reached"], three["collision"], three["timeout"]) == (4, 2, 1, 1)
    assert (six["runs"], six["reached"], six["collision"], six["timeout"]) == (3, 1, 0, 1)
    assert three["mean_time_s"] == 12.0 and three["median_time_s"] == 12.0
    assert six["mean_time_s"] == 20.0
    for g, (k, n) in ((three, (2, 4)), (six, (1, 3))):
        assert (g["reached_lo"], g["reached_hi"]) == pytest.approx(wilson_by_hand(k, n), abs=1e-12)
    assert (six["collision_lo"], six["collision_hi"]) == pytest.approx((0.0, 0.5614970317550454))
    hard = next(g for g in rate_table(rows, "difficulty") if g["value"] == "hard")
    assert (hard["runs"], hard["reached"], hard["timeout"]) == (4, 1, 2)
    lines = markdown_table(by_horizon, "dwa.predict_time").splitlines()
    assert lines[2] == (
        "| 3.0 | 4 | 0.500 [0.150, 0.850] | 0.250 [0.046, 0.699] | 0.250 [0.046, 0.699] "
        "| 12.0 | 12.0 |"
    )
    assert all(math.isnan(v) for v in wilson_interval(0, 0))  # no runs, no interval


def test_report_of_rows_in_python(tmp_path):
    rows = [{"run_id": str(i), "outcome": "reached" if i % 3 else "timeout", "params": "{}",
             "difficulty": "easy", "time_to_goal_s": 10.0 + i} for i in range(6)]  # fmt: skip
    files = write_report(rows, tmp_path / "r")
    assert sorted(p.name for p in files) == ["report.md", "time_to_goal.png"]
    assert "| easy | 6 | 0.667" in (tmp_path / "r" / "report.md").read_text()
