"""Random encounters: each inside its rule's definition, reproducible, loadable."""

import csv
import math

import numpy as np
import pytest

from usvplan.colregs import ColregsParams, Encounter, Role, classify
from usvplan.colregs.encounters import generate, write_encounter_worlds
from usvplan.colregs.imazu import SCALES
from usvplan.colregs.scaling import thresholds
from usvplan.errors import ParameterError
from usvplan.sim.scenario import load_scenario

WANT = {"head-on": Encounter.HEAD_ON, "crossing": Encounter.CROSSING,
        "overtaking": Encounter.OVERTAKING}  # fmt: skip


@pytest.mark.parametrize("scale", sorted(SCALES))
@pytest.mark.parametrize("kind", sorted(WANT))
def test_generated_encounters_are_of_their_kind_with_a_risk(kind, scale):
    sc = SCALES[scale]
    scenarios = generate(kind, 40, seed=3, scale=scale)
    assert len(scenarios) == 40
    params = ColregsParams(own_length=sc.own_length)
    roles = set()
    for s in scenarios:
        enc = s["encounter"]
        tg = enc["target"]
        x, y, heading_deg = s["start"]
        k, r = classify((x, y, math.radians(heading_deg), s["vehicle"]["v_max"]),
                        [tg["start"]], [tg["course"]], [tg["speed"]], params,
                        tgt_length=[tg["length"]])  # fmt: skip
        assert k[0] == WANT[kind]
        assert Role(int(r[0])).name.lower() == enc["role"]
        th = thresholds(sc.own_length, sc.own_speed, [tg["length"]], [tg["speed"]])
        assert enc["dcpa"] < th.risk_dcpa[0] and 0 < enc["tcpa"] <= th.risk_tcpa
        assert 0.6 * sc.target_length <= tg["length"] <= 2.0 * sc.target_length
        ob = s["obstacles"][0]
        np.testing.assert_allclose(ob["velocity"], tg["velocity"], atol=1e-6)
        roles.add(enc["role"])
    if kind == "crossing":
        assert roles == {"give_way", "stand_on"}  # both sides are drawn
    else:
        assert roles == {"give_way"}


def test_same_seed_same_worlds_and_they_load(tmp_path):
    a = generate("crossing", 5, seed=9)
    b = generate("crossing", 5, seed=9)
    c = generate("crossing", 5, seed=10)
    assert [s["obstacles"] for s in a] == [s["obstacles"] for s in b]
    assert [s["obstacles"] for s in a] != [s["obstacles"] for s in c]
    paths = write_encounter_worlds(2, 0, tmp_path)
    assert len(paths) == 6
    for p in paths:
        assert len(load_scenario(p).obstacles) == 1
    with open(tmp_path / "encounters.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["kind"] for r in rows] == ["head-on"] * 2 + ["crossing"] * 2 + ["overtaking"] * 2


def test_bad_arguments_are_refused():
    with pytest.raises(ParameterError, match="kind"):
        generate("pass", 1, 0)
    with pytest.raises(ParameterError, match="count"):
        generate("crossing", -1, 0)
    with pytest.raises(ParameterError, match="scale: expected one of usv, coastal, ship"):
        generate("crossing", 1, 0, scale="tanker")
    assert generate("head-on", 0, 0) == []
