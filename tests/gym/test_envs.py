"""usvplan.gym: Gymnasium conformance, determinism, spaces, vectorisation, the DWA as a policy."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import usvplan
import usvplan.gym
from usvplan.errors import ParameterError
from usvplan.gym import ENV_IDS, DWAPolicy

# a 40 m x 20 m bay with two islands; a vessel on a reciprocal course and a drifting buoy
BAY_ROWS = ["." * 40] * 4 + ["." * 12 + "#" * 5 + "." * 23] * 4 + ["." * 40] * 4
BAY_ROWS += ["." * 25 + "#" * 4 + "." * 11] * 3 + ["." * 40] * 5
HARBOUR = {
    "map": {"rows": BAY_ROWS},
    "start": [2.0, 10.0, 0.0],
    "goal": [37.0, 10.0],
    "planner": "astar",
    "time_limit": 80,
    "physics_dt": 0.1,
    "control_dt": 0.2,
    "seed": 4,
    "sensing_noise": 0.05,
    "vehicle": {"robot_radius": 0.4, "v_max": 1.5, "max_yaw_rate_deg": 45},
    "dwa": {"dt": 0.2, "predict_time": 3.0, "v_samples": 6, "omega_samples": 9},
    "obstacles": [
        {"name": "Tug", "kind": "vessel", "length": 2.5, "beam": 1.0,
         "velocity": [-0.7, 0.0], "start": [36.0, 11.0]},
        {"name": "mark", "radius": 0.4, "velocity": [0.0, -0.05], "start": [21.0, 13.0]},
    ],
}  # fmt: skip


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_passes(env_id):
    env = gymnasium.make(env_id, render_mode="rgb_array").unwrapped
    check_env(env, skip_render_check=False)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_with_a_seed_is_deterministic(env_id):
    env = gymnasium.make(env_id)
    actions = [np.array([0.8, 0.3 * np.sin(k)], dtype=np.float32) for k in range(15)]

    def episode(seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for a in actions:
            obs, reward, term, trunc, _ = env.step(a)
            out.append(np.append(obs.ravel(), [reward, term, trunc]))
        return np.concatenate([o.ravel() for o in out])

    first, again, other = episode(11), episode(11), episode(12)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)  # another seed: another world


def test_dwa_policy_reproduces_simulate():
    expected = usvplan.simulate(HARBOUR)
    env = gymnasium.make("usvplan/Traffic-v0", config={"scenario": HARBOUR})
    policy = DWAPolicy(env)
    obs, info = env.reset(seed=0)
    steps, total = 0, 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        steps, total = steps + 1, total + reward
        if terminated or truncated:
            break
    got = env.unwrapped.result
    assert got.outcome == expected.outcome == "reached" and terminated and not truncated
    assert len(got.trace["t"]) == len(expected.trace["t"])
    for column in ("x", "y", "psi", "u"):
        np.testing.assert_allclose(got.trace[column], expected.trace[column], atol=1e-9)
    per_control = round(HARBOUR["control_dt"] / HARBOUR["physics_dt"])
    assert steps == -(-(len(expected.trace["t"]) - 1) // per_control)
    assert total > 10.0  # the goal's bonus and the progress


def test_discrete_actions_and_kinematics_observation():
    env = gymnasium.make("usvplan/Traffic-v0", config={"scenario": HARBOUR, "action": "discrete"})
    obs, _ = env.reset(seed=0)
    assert env.action_space.n == 9 and obs.shape == (6, 7)
    # own ship: at rest; the goal dead ahead (heading east), 35 m off, beyond the range
    assert obs[0].tolist()[:5] == [1.0, 0.0, 0.0, 1.0, 0.0]
    assert obs[1:3, 0].tolist() == [1.0, 1.0] and not obs[3:].any()  # two obstacles of five
    cmd = env.unwrapped.command(8)  # full speed, turning to port at the maximum rate
    assert cmd.surge == 1.5 and cmd.omega == pytest.approx(np.radians(45))
    for _ in range(20):
        obs, *_ = env.step(7)  # full speed ahead
    assert obs[0, 1] > 0.5  # surge builds up


def test_vectorised_envs():
    envs = gymnasium.make_vec("usvplan/Navigate-v0", num_envs=2, vectorization_mode="sync")
    obs, _ = envs.reset(seed=[5, 6])
    assert obs.shape == (2, 36)
    obs, reward, term, trunc, _ = envs.step(np.zeros((2, 2), dtype=np.float32))
    assert obs.shape == (2, 36) and reward.shape == (2,) and not term.any() and not trunc.any()
    single = gymnasium.make("usvplan/Navigate-v0")
    np.testing.assert_array_equal(single.reset(seed=6)[0], envs.reset(seed=[5, 6])[0][1])
    envs.close()


def test_render_is_an_rgb_array_of_the_map():
    env = gymnasium.make("usvplan/Navigate-v0", render_mode="rgb_array",
                         config={"render_size": 200})  # fmt: skip
    env.reset(seed=1)
    image = env.render()
    assert image.shape == (200, 200, 3) and image.dtype == np.uint8
    dark = (image.sum(axis=2) < 300).mean()
    assert 0.01 < dark < 0.5  # the posts and the walls
    assert ((image[..., 0] > 180) & (image[..., 1] < 80)).any()  # own ship
    env.close()


@pytest.mark.parametrize(
    "config, message",
    [
        ({"observaton": {}}, "config.observaton: unknown key"),
        ({"observation": {"type": "camera"}}, "observation.type"),
        ({"action": "joystick"}, "action: 'continuous' or 'discrete'"),
    ],
)
def test_bad_config_is_a_parameter_error(config, message):
    with pytest.raises(ParameterError, match=message):
        usvplan.gym.NavigateEnv(config)


def test_a_seed_seen_again_replays_its_world_and_what_follows():
    actions = [np.array([0.9, 0.2 * np.cos(k)], dtype=np.float32) for k in range(12)]

    def play(env, seeds):
        out, worlds = [], []
        for seed in seeds:
            obs, _ = env.reset(seed=seed)
            out.append(obs)
            worlds.append(env.unwrapped.scenario)
            for a in actions:
                obs, reward, terminated, truncated, _ = env.step(a)
                out.append(np.append(obs, reward))
                if terminated or truncated:
                    break
        return out, worlds

    seeds = [5, 6, 5, None, 5, None]  # None: the env's generator goes on from the last
    got, worlds = play(gymnasium.make("usvplan/Navigate-v0"), seeds)
    expected, _ = play(gymnasium.make("usvplan/Navigate-v0", config={"world_cache": 0}), seeds)
    assert worlds[2] is worlds[0] and worlds[4] is worlds[0]  # kept, not drawn again
    assert worlds[3] is not worlds[0] and worlds[5] is not worlds[0]
    assert len(got) == len(expected)
    for a, b in zip(got, expected, strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_world_cache_keeps_the_most_recent_seeds():
    env = gymnasium.make("usvplan/Navigate-v0", config={"world_cache": 2}).unwrapped
    for seed in (1, 2, 1, 3):
        env.reset(seed=seed)
    assert list(env._worlds) == [1, 3]  # 2 was the least recently used
