"""Batched calls need their output plus O(block) bytes, not O(batch) temporaries (bytes traced by
tracemalloc, never seconds; ``scripts/bench_memory.py`` measures every call at n = 50 and 100)."""

from __future__ import annotations

import tracemalloc

import numpy as np

import urdfdyn as ud
from urdfdyn.engines._planar_aba import chunk_states, rnea_states
from urdfdyn.model.robot import from_text

MIB = 1 << 20


def _above_output(call) -> tuple[int, int]:
    """(peak traced bytes above the output, output bytes) of ``call()``."""
    tracemalloc.start()
    try:
        result = call()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return peak - result.nbytes, result.nbytes


def _states(n: int, batch: int):
    rng = np.random.default_rng(0)
    return (rng.uniform(-np.pi, np.pi, (batch, n)), rng.uniform(-2, 2, (batch, n)),
            rng.uniform(-5, 5, (batch, n)))


def test_pinocchio_mass_matrix_is_written_into_its_output():
    """One (B, n, n) array: the CRBA results go straight into it (before: a list of B matrices,
    their stack and a mirrored copy, about 3× the output)."""
    n, batch = 50, 1000                                   # output 19.5 MiB
    engine = ud.PinocchioDynamics(from_text(ud.PlanarArm.uniform(n).to_urdf(), geometry=False))
    q = _states(n, batch)[0]
    above, out = _above_output(lambda: engine.mass_matrix(q))
    # what remains is the (B, n) configuration and a few n×n matrices: 0.4 MiB here; a tenth of
    # the output leaves room for numpy's own bookkeeping and still fails any (B, n, n) temporary
    assert above <= 0.1 * out


def test_newton_euler_temporaries_do_not_grow_with_the_batch():
    """Forward dynamics (the articulated-body recursion) and inverse dynamics work in blocks of
    states: their bytes above the output are the same for 2 and for 10 blocks."""
    n = 50
    ne = ud.NewtonEulerDynamics(ud.PlanarArm.uniform(n))
    for call, block in ((ne.forward_dynamics, chunk_states(n)),
                        (ne.inverse_dynamics, rnea_states(n))):
        small, out_small = _above_output(lambda c=call, b=block: c(*_states(n, 2 * b)))
        large, out_large = _above_output(lambda c=call, b=block: c(*_states(n, 10 * b)))
        # the inputs are made inside the traced call (3 × (B, n)): subtract them; what is left
        # must not grow with B (1 MiB of slack for allocator noise, while the output grows by
        # more than 2 MiB, and O(B) temporaries, several (n, B) rows, by several times that)
        assert large - 3 * out_large <= small - 3 * out_small + MIB, call.__name__
        assert out_large - out_small > 2 * MIB
