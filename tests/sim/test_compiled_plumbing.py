"""roughnav.sim.borrow and roughnav.sim.generators: what the batched env's compiled loop uses to
pass records without reference counts and to draw from N numpy Generators."""

from __future__ import annotations

import numba as nb
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.sim import kernels as K
from roughnav.sim.borrow import borrow
from roughnav.sim.config import SimConfig
from roughnav.sim.fast import draw
from roughnav.sim.generators import N_FIELDS, addresses, generator_at
from roughnav.sim.records import Noise, Sensing


@nb.njit(cache=True)
def _borrowed_write(sensing, k, value):
    s = borrow(sensing)
    s.sonar[k] = value
    s.levels[:] = k
    return s.zones.sum() + s.sonar[k]


@nb.njit(cache=True)
def _borrowed_pair(pair):
    (a, scale), b = borrow(pair)
    return a.sum() * scale + b.sum()


def test_borrowed_views_read_and_write_the_callers_arrays():
    sensing = Sensing(np.zeros(9), np.arange(3.0), np.zeros(4, dtype=np.int64))
    assert _borrowed_write(sensing, 4, 2.5) == 3.0 + 2.5
    assert sensing.sonar[4] == 2.5 and (sensing.levels == 4).all()
    # nested tuples, scalars passed through
    assert _borrowed_pair(((np.ones(3), 2.0), np.arange(4.0))) == 6.0 + 6.0


@nb.njit(cache=True)
def _compiled_draws(table, i, params, noise, n):
    m = noise.uniform.shape[0]
    out = np.empty((n, 2 * m))
    for k in range(n):
        K.draw_noise(params, generator_at(table, i), noise)
        out[k, :m] = noise.uniform
        out[k, m:] = noise.normal
    return out


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), noise_std=st.sampled_from([0.0, 0.05]),
       dropout=st.sampled_from([0.0, 0.1]))
def test_a_generator_by_address_draws_what_numpy_draws(seed, noise_std, dropout):
    """Drawn in compiled code from the table row, the noise equals numpy's draws from the same
    Generator, and the Generator's state advances alike (Python draws after it agree)."""
    params = SimConfig(noise_std=noise_std, dropout=dropout).params()
    ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
    table = np.zeros((3, N_FIELDS), dtype=np.uintp)
    table[1] = addresses(ours)
    got = _compiled_draws(table, 1, params, Noise.zeros(), 5)
    noise = Noise.zeros()
    for k in range(5):
        draw(params, theirs, noise)
        want = np.concatenate((noise.uniform, noise.normal))
        assert np.array_equal(got[k], want)
    assert ours.bit_generator.state == theirs.bit_generator.state
    assert ours.random() == theirs.random()
