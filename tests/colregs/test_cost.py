"""colregs_cost on a fan of arcs: the rules pick the manoeuvre."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvplan.colregs import (
    CostParams,
    Encounter,
    Encounters,
    Role,
    Targets,
    classify,
    colregs_cost,
)
from usvplan.errors import ParameterError

NORTH, SOUTH, EAST, WEST = math.pi / 2, -math.pi / 2, 0.0, math.pi
OMEGAS = np.radians(np.linspace(-12, 12, 25))  # rad/s; index 12 is straight on
TIMES = np.linspace(0.5, 10.0, 20)


def fan(x=0.0, y=0.0, psi=NORTH, u=2.0, speeds=(2.0,)):
    """Exact constant-(u, omega) arcs from (x, y, psi): (S, T, 2), (S, T), per-sample (u, w)."""
    u_s, w_s = np.meshgrid(np.asarray(speeds), OMEGAS, indexing="ij")
    u_s, w_s = u_s.ravel(), w_s.ravel()
    head = psi + w_s[:, None] * TIMES[None]
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(np.abs(w_s) > 1e-12, u_s / np.where(w_s == 0, 1, w_s), np.inf)[:, None]
        dx = np.where(
            np.isfinite(r), r * (np.sin(head) - math.sin(psi)), u_s[:, None] * TIMES * math.cos(psi)
        )
        dy = np.where(np.isfinite(r), -r * (np.cos(head) - math.cos(psi)),
                      u_s[:, None] * TIMES * math.sin(psi))  # fmt: skip
    return np.stack([x + dx, y + dy], axis=-1), head, u_s, w_s


def targets(*rows):
    """rows of (x, y, course, speed); length 10 m, beam 3 m."""
    arr = np.array(rows, dtype=float).reshape(-1, 4)
    k = len(arr)
    return Targets(arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], np.full(k, 10.0), np.full(k, 3.0))


def encounters_for(own, tg):
    kind, role = classify(own, np.c_[tg.x, tg.y], tg.course, tg.speed)
    return Encounters(kind, role, np.full(len(kind), own[2]))


def best(own, tg, enc=None, speeds=(2.0,), params=None):
    xy, head, u_s, w_s = fan(*own[:3], speeds=speeds)
    enc = enc if enc is not None else encounters_for(own, tg)
    cost, terms = colregs_cost(xy, head, TIMES, own, tg, enc, params, terms=True)
    return cost, terms, u_s, w_s


def test_head_on_turns_to_starboard_and_port_is_inadmissible():
    own = (0.0, 0.0, NORTH, 2.0)
    tg = targets((5.0, 250.0, SOUTH, 2.0))  # nearly dead ahead, reciprocal
    enc = encounters_for(own, tg)
    assert enc.kind[0] == Encounter.HEAD_ON and enc.role[0] == Role.GIVE_WAY
    cost, terms, _, w = best(own, tg, enc)
    i = int(np.argmin(cost))
    assert w[i] < 0  # clockwise = starboard
    port_turns = w > math.radians(1)  # more than 5 deg to port at the end
    assert np.all(np.isinf(cost[port_turns]))
    assert np.all(np.isfinite(cost[w <= 0]))
    # the more to starboard, the less the alteration term (until it is readily apparent)
    app = terms["apparent"][w <= 0][::-1]
    assert np.all(np.diff(app) <= 1e-12)


def test_crossing_give_way_turns_to_starboard_and_passes_astern():
    # target from the starboard side heading west, collision at the origin in 100 s
    own = (0.0, -200.0, NORTH, 2.0)
    tg = targets((200.0, 0.0, WEST, 2.0))
    enc = encounters_for(own, tg)
    assert (enc.kind[0], enc.role[0]) == (Encounter.CROSSING, Role.GIVE_WAY)
    cost, terms, _, w = best(own, tg, enc)
    i = int(np.argmin(cost))
    assert w[i] < -math.radians(2)  # a real turn to starboard
    straight = 12
    assert terms["astern"][i] < terms["astern"][straight]
    # the chosen trajectory, continued, passes astern: at its CPA own ship is behind
    # the target's stern (west of it is ahead, the target heads west)
    assert np.isfinite(cost[i])


def test_stand_on_keeps_course_until_the_give_way_vessel_fails_to_act():
    # target from the port side heading east: own ship stands on
    own = (0.0, -300.0, NORTH, 2.0)
    tg = targets((-300.0, 0.0, EAST, 2.0))  # collision in 150 s > act_tcpa
    enc = encounters_for(own, tg)
    assert (enc.kind[0], enc.role[0]) == (Encounter.CROSSING, Role.STAND_ON)
    cost, terms, _, w = best(own, tg, enc)
    assert int(np.argmin(cost)) == 12  # straight on
    # later, the target has not given way: 40 s to collision, own ship acts
    own = (0.0, -80.0, NORTH, 2.0)
    tg = targets((-80.0, 0.0, EAST, 2.0))
    cost, terms, _, w = best(own, tg, enc)
    i = int(np.argmin(cost))
    assert w[i] < 0  # to starboard, never to port for a vessel on the port side
    assert np.all(np.isinf(cost[w > math.radians(1)]))
    assert terms["keep"].max() == 0.0 and terms["cpa"][i] < terms["cpa"][12]


def test_acting_stand_on_slackens_speed_and_drops_keeping_for_another():
    speeds = (1.5, 2.0)
    far = targets((-300.0, 0.0, EAST, 2.0))  # stand on, 150 s to collision: not acting
    enc = encounters_for((0.0, -300.0, NORTH, 2.0), far)
    _, terms, u, _ = best((0.0, -300.0, NORTH, 2.0), far, enc, speeds=speeds)
    assert terms["slow"].max() == 0.0 and terms["keep"][u == 1.5].min() > 0.0
    # 40 s to collision, the give-way vessel has not acted: slower costs less (rule 8(e))
    own = (0.0, -80.0, NORTH, 2.0)
    near = targets((-80.0, 0.0, EAST, 2.0))
    _, terms, u, _ = best(own, near, enc, speeds=speeds)
    assert terms["slow"][u == 1.5] == pytest.approx(np.full(25, 0.75), abs=1e-3)  # chord speed
    assert terms["slow"][u == 2.0] == pytest.approx(np.ones(25), abs=1e-3)
    # a second stand-on vessel, far off: acting for the first drops its keep term
    both = targets((-80.0, 0.0, EAST, 2.0), (-300.0, -220.0, EAST, 2.0))
    enc2 = Encounters(np.full(2, Encounter.CROSSING), np.full(2, Role.STAND_ON),
                      np.full(2, NORTH))  # fmt: skip
    _, terms, _, _ = best(own, both, enc2, speeds=speeds)
    assert terms["keep"].max() == 0.0 and terms["slow"].min() == pytest.approx(0.75, abs=1e-3)
    # acting, but only 20 m off the other's track: stopped here its domain would run over
    # own ship, so no slowing down
    close = targets((-40.0, -60.0, EAST, 2.0))
    _, terms, _, _ = best(own, close, enc, speeds=speeds)
    assert terms["slow"].max() == 0.0 and terms["cpa"].max() > 0.0


def test_overtaking_keeps_clear_and_never_enters_the_domain():
    own = (0.0, 0.0, NORTH, 3.0)
    tg = targets((0.0, 40.0, NORTH, 0.5))  # slow vessel ahead
    enc = encounters_for(own, tg)
    assert (enc.kind[0], enc.role[0]) == (Encounter.OVERTAKING, Role.GIVE_WAY)
    cost, _terms, _, w = best(own, tg, enc, speeds=(3.0,))
    assert np.isinf(cost[12])  # straight on runs into its domain
    i = int(np.argmin(cost))
    assert abs(w[i]) > math.radians(4) and np.isfinite(cost[i])
    # overtaking may pass either side: the port-side turns are admissible too
    assert np.isfinite(cost[w > math.radians(6)]).any()


def test_inside_a_domain_only_deeper_is_inadmissible():
    own = (0.0, 0.0, NORTH, 2.0)
    tg = targets((12.0, 0.0, NORTH, 2.0))  # beside us, same course, inside its domain
    enc = Encounters(np.array([0]), np.array([0]), np.array([NORTH]))
    cost, _terms, _, w = best(own, tg, enc)
    assert np.isinf(cost[w < -math.radians(2)]).all()  # toward it (it is on starboard)
    assert np.isfinite(cost[12])  # alongside at the same gap: no deeper
    # away from it: the sharp turns (a gentle one swings the stern toward it first)
    assert np.isfinite(cost[w >= math.radians(10)]).all()


def test_no_targets_costs_nothing_and_bad_shapes_raise():
    xy, head, _, _ = fan()
    empty = targets()
    enc = Encounters(np.zeros(0, int), np.zeros(0, int), np.zeros(0))
    assert np.all(colregs_cost(xy, head, TIMES, (0, 0, NORTH, 2.0), empty, enc) == 0)
    with pytest.raises(ParameterError, match="traj_heading"):
        colregs_cost(xy, head[:, :3], TIMES, (0, 0, NORTH, 2.0), empty, enc)
    with pytest.raises(ParameterError, match="times"):
        colregs_cost(xy, head, TIMES[::-1], (0, 0, NORTH, 2.0), empty, enc)
    with pytest.raises(ParameterError):
        CostParams(safe_dcpa=-1.0)


def _domain_reference(xy, head, own, tg, ps):
    """The domain term and 'enters' with every hull point against every target."""
    from usvplan.colregs.domain import DomainParams, domain_axes, domain_distance, hull_points

    axes = domain_axes(tg.length, tg.speed, DomainParams(ps.domain_model, ps.domain_scale))
    v = np.stack([np.cos(tg.course), np.sin(tg.course)], -1) * np.asarray(tg.speed)[:, None]
    centres = np.c_[tg.x, tg.y][None] + TIMES[:, None, None] * v[None]
    hull = hull_points(xy, head, ps.own_length, ps.own_beam)
    gaps = domain_distance(hull[:, :, :, None, :], centres[None, :, None], tg.course, axes)
    least = gaps.min(axis=(1, 2))
    now = domain_distance(hull_points(np.array(own[:2]), own[2], ps.own_length, ps.own_beam)
                          [:, None, :], np.c_[tg.x, tg.y][None], tg.course, axes)  # fmt: skip
    inside = now.min(axis=0) < ps.domain_margin
    enters = np.where(inside[None], gaps[:, :, -1].min(axis=1) < now[-1][None] - 1e-9,
                      least < ps.domain_margin).any(axis=1)  # fmt: skip
    return ps.w_domain * np.clip(1.0 - least / ps.domain_buffer, 0.0, 1.0).sum(axis=1), enters


@settings(max_examples=60, deadline=None)
@given(
    rows=st.lists(
        st.tuples(st.floats(-250, 250), st.floats(-250, 250), st.floats(-math.pi, math.pi),
                  st.floats(0.0, 3.0), st.floats(4.0, 25.0)),
        min_size=1, max_size=4,
    ),
)  # fmt: skip
def test_far_targets_skipped_exactly(rows):
    # the cost tests the hull against a domain only where a bound says it may matter:
    # the domain term and the vetoes equal those of testing every target
    own = (0.0, 0.0, NORTH, 2.0)
    arr = np.array(rows, dtype=float)
    tg = Targets(arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4], arr[:, 4] / 3)
    k = len(arr)
    enc = Encounters(np.zeros(k, np.int64), np.zeros(k, np.int64), np.full(k, NORTH))
    xy, head, _, _ = fan(*own[:3])
    ps = CostParams(domain_buffer=20.0)  # the reference's fixed buffer
    cost, terms = colregs_cost(xy, head, TIMES, own, tg, enc, ps, terms=True)
    domain, enters = _domain_reference(xy, head, own, tg, ps)
    np.testing.assert_allclose(terms["domain"], domain, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(np.isinf(cost), enters)


def test_a_port_turn_past_180_deg_from_the_start_is_still_a_port_turn():
    # head-on give-way, encounter started heading north; own ship now heads west (already
    # 90 deg to port) and the candidates turn up to 120 deg more: 210 deg to port is not
    # 150 to starboard (the wrapped end heading let such turns through)
    own = (0.0, 0.0, WEST, 2.0)
    tg = targets((0.0, 250.0, SOUTH, 2.0))
    enc = Encounters(np.array([Encounter.HEAD_ON]), np.array([Role.GIVE_WAY]), np.array([NORTH]))
    cost, _, _, w = best(own, tg, enc)
    assert np.all(np.isinf(cost[w > math.radians(1)]))  # every further turn to port
    assert np.all(np.isfinite(cost[w <= 0]))  # turning back to starboard is allowed


def test_spare_least_port_keeps_the_least_port_turn_admissible():
    # a ship turning to port faster than it can take off within a step: every candidate
    # ends further to port than now; the DWA's critic spares those turning least
    own = (0.0, 0.0, NORTH, 2.0)
    tg = targets((5.0, 250.0, SOUTH, 2.0))
    enc = encounters_for(own, tg)
    xy, head, _, w = fan(*own[:3])
    port = w > math.radians(2)
    args = (xy[port], head[port], TIMES, own, tg, enc)
    assert np.all(np.isinf(colregs_cost(*args)))  # the pure cost: every one vetoed
    spared = colregs_cost(*args, spare_least_port=True)
    least = w[port] == w[port].min()
    assert np.all(np.isfinite(spared[least]))
    assert np.all(np.isinf(spared[~least]))
