"""The sensor model: quantisation as numpy.round gives it, noise seeded, one-sample delay."""

import numpy as np

from mjfriction.run.sensors import SensorParams, Sensors


def _measure(params, values, seed=0):
    s = Sensors({"x": params}, np.random.default_rng(seed))
    return [s.measure({"x": v})["x"] for v in values]


def test_quantisation_equals_numpy_round_bit_for_bit():
    """``q*round(y/q)`` (Python's round, the fast path) equals ``q*numpy.round(y/q)`` bit for bit: halves to
    even, the sign of a zero kept (-0.0 for -0.3 q), huge values and non-finite ones through numpy.
    Mutations caught: round half up (floor(k + 0.5)), a zero that loses its sign, an overflow on inf."""
    q = 1e-3
    rng = np.random.default_rng(3)
    ys = np.concatenate([rng.normal(0.0, 0.01, 2000), np.array([0.5, 1.5, 2.5, -0.5, -1.5, -0.3, 0.3]) * q,
                         [-0.0, 0.0, 1e300, -1e300, 4.6e12, np.inf, -np.inf, np.nan]])
    got = np.array(_measure(SensorParams(quantization=q), ys))
    want = q * np.round(ys / q)
    assert np.array_equal(np.signbit(got), np.signbit(want))
    np.testing.assert_array_equal(got, want)
    assert got[2000] == 0.0 and got[2001] == 2 * q and got[2002] == 2 * q  # halves to even


def test_noise_is_seeded_and_delay_is_one_sample():
    """The same seed gives the same noise; delay = 1 returns the previous sample (the first one twice)."""
    p = SensorParams(noise_std=0.1)
    a, b, c = _measure(p, [0.0] * 5, 1), _measure(p, [0.0] * 5, 1), _measure(p, [0.0] * 5, 2)
    assert a == b and a != c and np.std(a) > 0
    assert _measure(SensorParams(delay=1), [1.0, 2.0, 3.0]) == [1.0, 1.0, 2.0]


def test_noise_drawn_ahead_is_the_scalar_draws_stream():
    """The sensors draw their standard normals 1024 at a time; the noise added is, sample by sample and
    signal by signal, what one scalar draw per noisy value gives (the logs of every seeded run stay as they
    were). Mutation caught: the block consumed from the wrong end, a draw per block skipped, a second noisy
    signal sharing the first one's draw."""
    import numpy as np

    from mjfriction.run.sensors import SensorParams, Sensors

    params = {"x": SensorParams(noise_std=0.5), "v": SensorParams(noise_std=2.0), "f": SensorParams()}
    s = Sensors(params, np.random.default_rng(7))
    rng = np.random.default_rng(7)
    for k in range(3000):  # crosses two refills
        true = {"x": 0.1 * k, "v": -0.2 * k, "f": 3.0}
        got = s.measure(true)
        assert got == {"x": 0.1 * k + 0.5 * float(rng.standard_normal()),
                       "v": -0.2 * k + 2.0 * float(rng.standard_normal()), "f": 3.0}, k
