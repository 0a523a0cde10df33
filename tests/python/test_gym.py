"""The Gymnasium environment against real SUMO."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lanegame
import lanegame.gym
from lanegame.gym import ACTIONS, LaneChangeEnv

# The ego's first 20 s of the bundled flow scenario.
SHORT = {"duration_s": 20}


def test_the_environment_passes_gymnasiums_checker():
    env = gymnasium.make("lanegame/LaneChange-v0", set=SHORT)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_an_episode_follows_adaptives_advice_to_the_lane_change():
    env = LaneChangeEnv(set=SHORT)
    obs, info = env.reset(seed=3)
    assert obs.shape == env.observation_space.shape and env.observation_space.contains(obs)
    assert set(info["advice"]) == {"nominal", "adaptive", "robust"}
    assert all(0.0 <= p <= 1.0 for p in info["belief"].values())
    steps, rewards = 0, []
    while True:
        obs, reward, terminated, truncated, info = env.step(ACTIONS.index(info["advice"]["adaptive"]))
        steps += 1
        rewards.append(reward)
        if terminated or truncated:
            break
    assert terminated and info["lane_changed"] and not info["collided"]
    assert all(r <= 0.0 for r in rewards)  # every term of the reward is a cost
    assert rewards[-1] > rewards[0]  # and the target lane's cost falls as the ego gets there
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.close()
    assert steps >= 2 and np.isfinite(rewards).all()


def test_the_same_seed_gives_the_same_observations():
    env = LaneChangeEnv(set=SHORT, advice=False)
    a = [env.reset(seed=7)[0]] + [env.step(0)[0] for _ in range(3)]
    b = [env.reset(seed=7)[0]] + [env.step(0)[0] for _ in range(3)]
    env.close()
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_bad_actions_and_scenarios_are_refused():
    env = LaneChangeEnv(set=SHORT)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action 9 is out of range"):
        env.step(9)
    with pytest.raises(ValueError, match="action -1 is out of range"):
        env.step(-1)
    env.close()
    with pytest.raises(ValueError, match="flow scenarios in SUMO"):
        LaneChangeEnv(scenario=lanegame.bundled_scenario("paper.toml"))
    with pytest.raises(ValueError, match="unknown field"):
        LaneChangeEnv(set={"flow.no_such": 1})
    with pytest.raises(ValueError, match="neighbours: -2 is out of range"):
        LaneChangeEnv(neighbours=-2)


def test_two_environments_run_in_parallel_processes():
    envs = gymnasium.vector.AsyncVectorEnv([lambda: LaneChangeEnv(set=SHORT, advice=False) for _ in range(2)])
    obs, info = envs.reset(seed=[1, 2])
    assert obs.shape == (2,) + envs.single_observation_space.shape
    assert not np.array_equal(obs[0], obs[1])  # two different runs
    for _ in range(3):
        obs, reward, terminated, truncated, info = envs.step(np.zeros(2, dtype=np.int64))
    assert obs.shape[0] == 2 and reward.shape == (2,)
    envs.close()
