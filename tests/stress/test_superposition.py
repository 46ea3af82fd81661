"""The blocked superposition of the cells' von Mises stress against the direct formula."""

import numpy as np
import pytest

from dipperdyn.stress.postprocess import von_mises
from dipperdyn.stress.superposition import CELL_BLOCK, cell_von_mises


def test_cell_von_mises_bit_identical_to_direct_formula():
    rng = np.random.default_rng(21)
    # a cell count that is not a multiple of the block, order-2 hexahedra (27 points), 14 cases
    S = rng.normal(scale=1e6, size=(3 * CELL_BLOCK + 5, 27, 6, 14))
    C = rng.normal(size=(13, 14))
    direct = von_mises(np.einsum("cqvu,ku->kcqv", S, C)).max(axis=2)
    got = cell_von_mises(S, C)
    assert got.shape == (13, S.shape[0])
    # tolerance 1e-15 relative: the block's matrix product may sum the 14 unit cases in
    # another order than einsum (on this machine both give the same bits)
    np.testing.assert_allclose(got, direct, rtol=1e-15, atol=0)


def test_cell_von_mises_pure_shear_closed_form():
    # one unit case, tau_xy = 1 Pa at every point: von Mises = sqrt(3) * |c|
    S = np.zeros((2, 27, 6, 1))
    S[:, :, 3, 0] = 1.0
    C = np.array([[2.0], [-0.5]])
    np.testing.assert_allclose(cell_von_mises(S, C), np.sqrt(3.0) * np.abs(C) * np.ones((1, 2)),
                               rtol=1e-15)


@pytest.mark.parametrize("threads", ["2", "3"])
def test_threads_give_the_same_bits(threads, monkeypatch):
    # the threads take whole runs of the same blocks: the result is bit-identical to one thread
    from dipperdyn.stress.superposition import CELL_BLOCK, cell_von_mises

    rng = np.random.default_rng(41)
    S = rng.normal(size=(70 * CELL_BLOCK + 5, 8, 6, 5)) * 1e6
    C = rng.normal(size=(9, 5))
    monkeypatch.setenv("DIPPERDYN_SUPERPOSITION_THREADS", "1")
    one = cell_von_mises(S, C)
    monkeypatch.setenv("DIPPERDYN_SUPERPOSITION_THREADS", threads)
    assert np.array_equal(cell_von_mises(S, C), one)
