"""Variable-amplitude growth against the Paris closed form, the plain cycle-by-cycle loop and
today's constant-amplitude chain."""

from __future__ import annotations

import numpy as np
import pytest

from dipperdyn.fatigue.growth import (GrowthCycles, days_to_size, grow_cycle_by_cycle,
                                      growth_cycles, newman_raju_unit_sif)
from dipperdyn.fracture.crack import crack_preset
from dipperdyn.fracture.life import paris_life
from dipperdyn.fracture.sif import SiteStress, newman_raju_delta_k

C, M = 5.89e-12, 3.27  # Diss. (7.14)


def centre_crack(c):
    """ΔK per unit membrane stress of a centre crack in an infinite plate, sqrt(pi c)."""
    c = np.atleast_1d(np.asarray(c, float))
    z = np.zeros_like(c)
    return np.stack([np.sqrt(np.pi * c), z, z, z])


def test_identical_cycles_equal_paris_closed_form():
    s = 80e6
    n_day = 2800.0
    cyc = GrowthCycles(np.array([s]), np.array([0.0]), np.array([0.0]), np.array([n_day]))
    c0, c1 = 0.005, 0.05
    g = days_to_size(c0, c1, cyc, centre_crack, C, M)
    k = C * (s / 1e6 * np.sqrt(np.pi)) ** M
    N = (c0 ** (1 - M / 2) - c1 ** (1 - M / 2)) / ((M / 2 - 1) * k)
    # 8-node Gauss-Legendre on 128 geometric panels: relative error far below 1e-10
    assert g.days == pytest.approx(N / n_day, rel=1e-10)
    assert g.error < 1e-8 * g.days


def test_block_sequence_equals_cycle_weighted_sum():
    # blocks of 3 different ranges (one with R = 0.3, Walker), repeated 400 times; plain loop
    # per cycle against the integrated form with the same counts per block. They differ by
    # the change of c within a block: bounded by block_error (growth per block / c, here
    # 4e-4); tolerance 1e-4 (measured 8e-6).
    dm = np.array([60e6, 120e6, 90e6])
    R = np.array([0.0, 0.0, 0.3])
    block_m = np.repeat(dm, [50, 10, 20])
    block_R = np.repeat(R, [50, 10, 20])
    c0, blocks = 0.01, 400
    n, c_end = grow_cycle_by_cycle(c0, np.inf, block_m, np.zeros_like(block_m), block_R, centre_crack,
                                   C, M, 0.5, max_cycles=80 * blocks)
    assert n == 80 * blocks and c_end > 1.1 * c0
    cyc = GrowthCycles(dm, np.zeros(3), R, np.array([50.0, 10.0, 20.0]))  # per "day" = per block
    g = days_to_size(c0, c_end, cyc, centre_crack, C, M, 0.5)
    # the stated bound (growth in one block over c) holds, and the error is far below it
    assert abs(g.days - blocks) / blocks <= g.block_error
    assert g.days == pytest.approx(blocks, rel=1e-4)


def test_threshold_stops_small_cycles():
    cyc = GrowthCycles(np.array([20e6, 100e6]), np.zeros(2), np.zeros(2), np.array([1000.0, 10.0]))
    only_big = GrowthCycles(np.array([100e6]), np.zeros(1), np.zeros(1), np.array([10.0]))
    th = 20 * np.sqrt(np.pi * 0.02) * 1.01  # above the small cycle's ΔK up to c = 0.02 m
    a = days_to_size(0.005, 0.02, cyc, centre_crack, C, M, dk_th=th)
    b = days_to_size(0.005, 0.02, only_big, centre_crack, C, M)
    assert a.days == pytest.approx(b.days, rel=1e-9)


def test_newman_raju_constant_amplitude_equals_todays_chain():
    # one cycle per dig at the dig's range: the same days as fracture.life.paris_life on
    # newman_raju_delta_k (the chain of `dipperdyn life --sif newman-raju`)
    crack = crack_preset("V")
    st = SiteStress(120e6, 30e6)
    k = newman_raju_unit_sif(crack)
    gc = growth_cycles([150e6], [0.0], [120e6], [0.0], [30e6], [0.0], [2800.0])
    g = days_to_size(0.01, 0.08, gc, k, C, M, gamma=0.5)
    ref = paris_life(newman_raju_delta_k(crack, stress=st), 0.01, 0.08, C, M).cycles / 2800.0
    assert g.days == pytest.approx(ref, rel=1e-8)


def test_closure_rule_and_r():
    # a cycle from -50 to 100 MPa counts from zero (closed crack), R = 0
    gc = growth_cycles([100e6, 100e6, -10e6], [-50e6, 40e6, -60e6], [100e6, 100e6, -10e6],
                       [-50e6, 40e6, -60e6], [0, 0, 0], [0, 0, 0], [1, 1, 1])
    assert gc.d_membrane == pytest.approx([100e6, 60e6])
    assert gc.R == pytest.approx([0.0, 0.4])


def _gc(s, n):
    s = np.atleast_1d(np.asarray(s, float))
    return GrowthCycles(s, np.zeros_like(s), np.zeros_like(s), np.atleast_1d(np.asarray(n, float)))


def test_ordered_identical_days_equal_paris_closed_form():
    # the same day repeated: growth day after day in order, then the integrated rest, equals
    # the closed form; the day-by-day step (rate at the day's start) errs by at most the growth
    # in one day over c (block_error), here about 1e-3
    from dipperdyn.fatigue.growth import days_to_size_ordered

    s, n_day, c0, c1 = 80e6, 2800.0, 0.005, 0.05
    k = C * (s / 1e6 * np.sqrt(np.pi)) ** M
    N = (c0 ** (1 - M / 2) - c1 ** (1 - M / 2)) / ((M / 2 - 1) * k)
    for n_blocks in (10, 3000):  # the crack gets critical after the sequence / within it
        g = days_to_size_ordered(c0, c1, [_gc(s, n_day)] * n_blocks, np.ones(n_blocks), _gc(s, n_day),
                                 centre_crack, C, M)
        assert g.days == pytest.approx(N / n_day, rel=max(g.block_error, 1e-10))
        assert np.all(np.diff(g.c) >= 0) and np.all(np.diff(g.t_days) >= 0) and g.c[-1] == pytest.approx(c1)


def test_cycles_are_consumed_in_order():
    # days of 400 cycles of 100 MPa ("big") and days of 4000 of 30 MPa ("small"), the same
    # number of each, in three orders. Alternating (big, small, big, ...) or (small, big, ...)
    # the ordered growth equals the order-blind integrated form of the average day, to the
    # day-step error (block_error, about 1 %; measured 0.2 %). All big days first, the crack
    # gets critical within them: the life is half that of the small days first. A threshold
    # that stops the small cycles below c = 6 mm makes the small-first order longer still and
    # leaves the big-first order (which never meets a small day) unchanged.
    from dipperdyn.fatigue.growth import days_to_size_ordered

    big, small = _gc(100e6, 400.0), _gc(30e6, 4000.0)
    avg = GrowthCycles(np.array([100e6, 30e6]), np.zeros(2), np.zeros(2), np.array([200.0, 2000.0]))
    c0, c1, n = 0.004, 0.06, 1000
    ones = np.ones(2 * n)
    whole = days_to_size(c0, c1, avg, centre_crack, C, M)
    for order in ([big, small] * n, [small, big] * n):
        g = days_to_size_ordered(c0, c1, order, ones, avg, centre_crack, C, M)
        assert g.days == pytest.approx(whole.days, rel=g.block_error)
    front = days_to_size_ordered(c0, c1, [big] * n + [small] * n, ones, avg, centre_crack, C, M)
    back = days_to_size_ordered(c0, c1, [small] * n + [big] * n, ones, avg, centre_crack, C, M)
    assert front.days < 0.6 * back.days
    th = 30 * np.sqrt(np.pi * 0.006)
    front_th = days_to_size_ordered(c0, c1, [big] * n + [small] * n, ones, avg, centre_crack, C, M, dk_th=th)
    back_th = days_to_size_ordered(c0, c1, [small] * n + [big] * n, ones, avg, centre_crack, C, M, dk_th=th)
    assert front_th.days == pytest.approx(front.days, rel=1e-12) and back_th.days > 1.05 * back.days
