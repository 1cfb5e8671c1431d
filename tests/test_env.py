"""The wagon as a dm_control environment shares the plant and friction of the runner."""

import numpy as np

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
