"""The wagon as a dm_control environment shares the plant and friction of the runner."""

import numpy as np
import pytest

from mjfriction.envs import load_wagon


def test_dm_control_environment_steps_and_sticks():
    env = load_wagon(time_limit=2.0)
    try:
        assert env.action_spec().shape == (1,)
        ts = env.reset()
        assert set(ts.observation) == {"position", "velocity", "driver", "error"}
        n = 0
        while not ts.last():
            ts = env.step(np.array([-8.0]))  # cancels the 8 N preload: the wagon must stay stuck
            n += 1
        assert n == 200
        assert abs(ts.observation["velocity"][0]) < 1e-9 and abs(ts.observation["position"][0]) < 1e-9
        ts = env.reset()
        for _ in range(100):
            ts = env.step(np.array([5.0]))  # 13 N > 8 N static: breakaway
        assert ts.observation["position"][0] > 0.01
    finally:
        env.physics.plant.close()


# -- every testbed as a dm_control environment built from a scenario (envs/scenario_env.py) -----------------
import unittest  # noqa: E402

from dm_env import test_utils  # noqa: E402

TESTBEDS = {"wagon": "p1_pid", "motor": "p4_pid", "pendulum": "p2_md", "rotor": "p3_position",
            "servo": "p0_design1", "arm2": "arm2_lugre_pd"}


def _mixin_case(scenario: str):
    class Case(test_utils.EnvironmentTestMixin, unittest.TestCase):
        def make_object_under_test(self):
            from mjfriction.envs import from_scenario

            env = from_scenario(scenario, time_limit=0.05)
            self.addCleanup(env.close)
            return env
    Case.__name__ = f"EnvironmentTest_{scenario}"
    return Case


for _name, _sc in TESTBEDS.items():
    globals()[f"TestDmEnv_{_name}"] = _mixin_case(_sc)


def test_scenario_env_holds_the_normalised_action_and_measures_through_the_sensors():
    """The motor (±10 V amplifier): action 0.5 holds 5 V (the control range spans [-1, 1]); the observation's
    measured position is the scenario's encoder reading (quantised to its resolution, not the true angle);
    the error is reference minus measured; the reward is exp(-(e/0.01)^2). Mutation caught: the action not
    scaled by the control range, the true state observed instead of the sensors'."""
    from mjfriction.envs import from_scenario
    from mjfriction.run.scenario import load_scenario

    sc = load_scenario("p4_pid")
    env = from_scenario("p4_pid", time_limit=0.2)
    try:
        ts = env.reset()
        names = env.task.observation_names(env.physics)
        for _ in range(5):
            ts = env.step(np.array([0.5]))
        aid = env.physics.plant._ctrl_ids["u"]
        assert env.physics.data.ctrl[aid] == pytest.approx(5.0)
        i = names["measured"].index("x")
        q = sc.sensors["x"].quantization
        assert q > 0 and ts.observation["measured"][i] == pytest.approx(round(ts.observation["measured"][i] / q) * q)
        true_x = env.physics.plant.true_state()["x"]
        assert ts.observation["measured"][i] != true_x
        e = ts.observation["error"][0]
        assert e == pytest.approx(
            ts.observation["reference"][names["reference"].index("x_d")] - ts.observation["measured"][i]
        )
        assert ts.reward == pytest.approx(np.exp(-(e / 0.01) ** 2))
    finally:
        env.close()


def test_gymnasium_wrapper_passes_gymnasiums_env_checker():
    """envs/gym.py over the servo scenario: Gymnasium's own env_checker (spaces, reset/step API, seeding
    determinism) passes; an episode ends truncated at its time limit."""
    from gymnasium.utils.env_checker import check_env

    from mjfriction.envs.gym import gym_env

    env = gym_env("p0_design1", time_limit=0.05)
    try:
        check_env(env, skip_render_check=True)
        obs, _ = env.reset(seed=3)
        assert env.observation_space.contains(obs)
        done = False
        while not done:
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            done = term or trunc
        assert trunc and not term and 0.0 <= r <= 1.0
    finally:
        env.close()


def test_scenario_env_reward_and_observation_share_one_noisy_reading():
    """With noisy encoders (p3_move: 0.5 count of noise), the reward is computed from the very error the
    observation reports: the sensors are read once per control period. Mutation caught: each of reward and
    observation reading the sensors itself (two noise draws per step, the reward off the observed error)."""
    from mjfriction.envs import from_scenario

    env = from_scenario("p3_move", time_limit=0.05, reward_scale=1e-3)
    try:
        env.reset()
        for _ in range(40):
            ts = env.step(np.zeros(env.action_spec().shape))
            assert ts.reward == pytest.approx(float(np.mean(np.exp(-(ts.observation["error"] / 1e-3) ** 2))))
    finally:
        env.close()


def test_headless_import_is_quiet_and_gymnasium_make_finds_the_scenarios():
    """In a fresh interpreter without a display: importing the environments prints nothing (was: GLFW's
    "DISPLAY environment variable is missing"), and gymnasium.make("mjfriction.envs.gym:mjfriction/<name>-v0")
    builds a shipped scenario's environment that resets and steps. Mutations caught: MUJOCO_GL left unset,
    the scenarios not registered, a sweep registered as an environment."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL")}
    code = ("import gymnasium, mjfriction.envs\n"
            "e = gymnasium.make('mjfriction.envs.gym:mjfriction/p0_design1-v0', time_limit=0.05)\n"
            "o, _ = e.reset(seed=1)\n"
            "o, r, term, trunc, _ = e.step(e.action_space.sample())\n"
            "from mjfriction.envs.gym import ENV_IDS\n"
            "assert 'mjfriction/p1_pid-v0' in ENV_IDS and 'mjfriction/p1_stickslip_map-v0' not in ENV_IDS\n"
            "print('ok', sorted(o))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0 and r.stdout.startswith("ok ['error', 'measured', 'reference']"), r.stderr
    assert "GLFW" not in r.stderr and "DISPLAY" not in r.stderr, r.stderr


@pytest.mark.parametrize("code", [
    "import gymnasium\ne = gymnasium.make('mjfriction:mjfriction/p0_design1-v0')",
    "import gymnasium, mjfriction, sys\nassert 'dm_control' not in sys.modules\n"
    "e = gymnasium.make('mjfriction/p0_design1-v0')"])
def test_gymnasium_make_finds_a_shipped_scenario_in_a_fresh_interpreter(code):
    """Gymnasium 1.x has no entry-point discovery: the module prefix, or mjfriction imported after Gymnasium,
    registers the ids; each has the scenario's episode as max_episode_steps (100 s at 10 ms), and registering
    imports no dm_control. Mutations caught: no registration at ``import mjfriction`` (NamespaceNotFound),
    max_episode_steps None."""
    import subprocess
    import sys

    full = (code + "\nassert e.spec.max_episode_steps == 10000, e.spec.max_episode_steps\n"
            "o, _ = e.reset(seed=1)\nprint('ok', sorted(o))\n")
    r = subprocess.run([sys.executable, "-c", full], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and r.stdout.startswith("ok ['error', 'measured', 'reference']"), r.stderr
