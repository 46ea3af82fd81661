"""Rainflow counting: ASTM E1049-85 worked example, a second library, the duty shortcuts."""

from __future__ import annotations

import numpy as np
import pytest
import rainflow

from dipperdyn.fatigue.counting import count_cycles, count_direct, count_sequence, rainflow_matrix

#: ASTM E1049-85 (2011) Fig. 6 / 5.4.4 worked example and its printed counts (range -> cycles).
ASTM_SERIES = [-2, 1, -3, 5, -1, 3, -4, 4, -2]
ASTM_COUNTS = {3: 0.5, 4: 1.5, 6: 0.5, 8: 1.0, 9: 0.5}


def _by_range(ranges, counts) -> dict:
    out: dict = {}
    for r, n in zip(np.round(ranges, 9), counts):
        out[float(r)] = out.get(float(r), 0.0) + float(n)
    return out


def test_astm_example_rainflow_library():
    assert dict(rainflow.count_cycles(ASTM_SERIES)) == ASTM_COUNTS


def test_astm_example_our_count():
    # the four-point count with the residue as half cycles reproduces the printed counts
    c = count_direct(ASTM_SERIES, residue="half")
    assert _by_range(c.ranges, c.count) == ASTM_COUNTS
    assert c.total == sum(ASTM_COUNTS.values())


def _multiset(c) -> dict:
    d: dict = {}
    for a, b, n in zip(c.values[c.start], c.values[c.end], c.count):
        key = (min(a, b), max(a, b))
        d[key] = d.get(key, 0.0) + n
    return d


@pytest.mark.parametrize("seed", range(8))
def test_random_against_rainflow_library(seed):
    # seeded random history: the full cycles of fatpack's four-point count equal the full
    # cycles of the ASTM three-point count (rainflow); residue half cycles equal too
    y = np.random.default_rng(seed).normal(size=400).cumsum()
    ours = count_direct(y, residue="half")
    ref: dict = {}
    for rng_, mean, n, i0, i1 in rainflow.extract_cycles(y.tolist()):
        key = (min(y[i0], y[i1]), max(y[i0], y[i1]))
        ref[key] = ref.get(key, 0.0) + n
    assert _multiset(ours) == ref


@pytest.mark.parametrize("seed", range(6))
def test_sequence_equals_direct_count(seed):
    # chaining the variants' residues gives exactly the point-by-point count of the
    # concatenated history (exact equality of the cycle multisets)
    rng = np.random.default_rng(100 + seed)
    V = int(rng.integers(1, 6))
    revs = [np.r_[0.0, rng.normal(size=int(rng.integers(3, 25))).cumsum(), 0.0] * 1e6 for _ in range(V)]
    seq = rng.integers(0, V, size=int(rng.integers(1, 300)))
    for residue in ("repeat", "half"):
        a = count_sequence(revs, seq, residue)
        b = count_direct(np.concatenate([revs[v] for v in seq]), residue)
        assert _multiset(a) == _multiset(b)


def test_count_cycles_is_the_weighted_sum():
    rng = np.random.default_rng(7)
    revs = [rng.normal(size=30).cumsum() for _ in range(3)]
    n = np.array([5.0, 0.0, 2.5])
    c = count_cycles(revs, n)
    ref: dict = {}
    for r, k in zip(revs, n):
        for key, val in _multiset(count_direct(r)).items():
            ref[key] = ref.get(key, 0.0) + k * val
    ref = {k: v for k, v in ref.items() if v}
    assert _multiset(c) == pytest.approx(ref, rel=1e-12)


def test_rainflow_matrix_keeps_counts():
    y = np.random.default_rng(3).normal(size=500).cumsum()
    c = count_direct(y)
    H, re, me = rainflow_matrix(c.ranges, c.means, c.count)
    assert H.sum() == pytest.approx(c.total)
    assert re[0] == 0.0 and re[-1] == pytest.approx(c.ranges.max())


@pytest.mark.parametrize("seed", range(4))
def test_peak_valley_equals_rainflow_reversals(seed):
    # the vectorized junction filter keeps the same values as rainflow.reversals, plateaus
    # (repeated values, as chained residues of one variant have) included
    rng = np.random.default_rng(50 + seed)
    y = np.round(rng.normal(size=3000).cumsum(), 0)  # rounding makes flat stretches
    from dipperdyn.fatigue.counting import peak_valley

    ref = np.array([v for _, v in rainflow.reversals(y.tolist())])
    assert np.array_equal(peak_valley(y), ref)


def test_cross_cycle_range_is_counted_in_sequence_only():
    # two digs: peak 100 then valley -20 (dig A), peak 60 then valley -80 (dig B), each back
    # to 0. The whole history pairs A's 100 with B's -80 (range 180, ASTM over the sequence);
    # counting each dig on its own never sees a range above B's own 140.
    a = np.array([0.0, 100.0, -20.0, 0.0])
    b = np.array([0.0, 60.0, -80.0, 0.0])
    seq = np.array([0, 1] * 50)
    whole = count_sequence([a, b], seq)
    per = count_cycles([a, b], np.bincount(seq))
    assert whole.ranges[whole.count > 0].max() == 180.0
    assert per.ranges.max() == 140.0
    # and the Miner sum (m = 3) of the whole history is the larger: 180^3 + 80^3 > 140^3 + 120^3
    assert np.sum(whole.count * whole.ranges**3) > np.sum(per.count * per.ranges**3)
    assert whole.total == pytest.approx(per.total)  # same number of cycles, paired differently


@pytest.mark.parametrize("seed", range(4))
def test_blocks_add_up_to_the_whole_sequence(seed):
    # counting block after block with the stack carried over is the same pass: the dated
    # cycles sum to exactly the whole-sequence count (and to the point-by-point count)
    from dipperdyn.fatigue.counting import count_sequence_blocks

    rng = np.random.default_rng(300 + seed)
    V = int(rng.integers(2, 6))
    revs = [np.r_[0.0, rng.normal(size=int(rng.integers(3, 20))).cumsum(), 0.0] * 1e6 for _ in range(V)]
    seq = rng.integers(0, V, size=int(rng.integers(50, 400)))
    for residue in ("repeat", "half"):
        total, blocks = count_sequence_blocks(revs, seq, int(rng.integers(1, 40)), residue)
        whole = count_sequence(revs, seq, residue)
        assert _multiset(total) == pytest.approx(_multiset(whole), rel=1e-12)
        assert sum(b.total for b in blocks) == pytest.approx(whole.total, rel=1e-12)


def test_blocks_date_the_cross_cycle_range():
    # A B | A B in blocks of two digs: in the first block only B's 60 with A's -20 closes (80);
    # the 180 of A's peak with B's valley stays open on the stack and closes in the second
    # block, when A's 100 comes again
    from dipperdyn.fatigue.counting import count_sequence_blocks

    a = np.array([0.0, 100.0, -20.0, 0.0])
    b = np.array([0.0, 60.0, -80.0, 0.0])
    total, blocks = count_sequence_blocks([a, b], np.array([0, 1, 0, 1]), 2, "half")
    first, second = (_by_range(x.ranges[x.count > 0], x.count[x.count > 0]) for x in blocks)
    assert first == {80.0: 1.0}
    assert second.get(180.0, 0.0) >= 1.0
    assert total.total == pytest.approx(sum(x.total for x in blocks))


@pytest.mark.parametrize("seed", range(3))
def test_chained_pass_equals_fatpack(seed):
    # pyLife's compiled four-point loop against fatpack's on a long seeded reversal sequence
    # (repeated values included, as chained residues have): the same cycles, the same residue
    import fatpack
    from collections import Counter

    from dipperdyn.fatigue.counting import chained_pass, peak_valley

    rng = np.random.default_rng(700 + seed)
    rev = peak_valley(np.round(rng.normal(size=20000).cumsum() * 3, 0) * 1e6)
    a, ra = chained_pass(rev)
    b, rb = fatpack.find_rainflow_cycles(rev)
    assert Counter(map(tuple, a.tolist())) == Counter(map(tuple, np.asarray(b).tolist()))
    assert np.array_equal(ra, rb)


def _blocks_reference(revs, seq, block, residue):
    """Block after block, a new four-point pass over the stack left by the last block and this
    block's chained residues (the former implementation, kept as the reference)."""
    from dipperdyn.fatigue.counting import (_first_pass, _residue_cycles, _reversals, chain_residues,
                                            chained_pass)

    first = [_first_pass(_reversals(np.asarray(r, float))) for r in revs]
    res_v = [r for _, r in first]
    owner = np.repeat(np.arange(len(seq)), np.array([len(r) for r in res_v])[seq]) // block
    from dipperdyn.fatigue.counting import peak_valley

    chained, kept = peak_valley(chain_residues(res_v, seq), return_index=True)
    owner = owner[kept]
    n_blocks = -(-len(seq) // block)
    stack, out = np.zeros(0), []
    for b in range(n_blocks):
        cyc, stack = chained_pass(np.concatenate([stack, chained[owner == b]]))
        d: dict = {}
        for x, y in cyc.tolist():
            d[(x, y)] = d.get((x, y), 0.0) + 1.0
        for v in seq[b * block:(b + 1) * block]:
            for x, y in first[v][0].tolist():
                d[(x, y)] = d.get((x, y), 0.0) + 1.0
        out.append(d)
    for x, y, n in _residue_cycles(stack, residue).tolist():
        out[-1][(x, y)] = out[-1].get((x, y), 0.0) + n
    return out


def _dated(c) -> dict:
    return {(float(c.values[a]), float(c.values[b])): float(n) for a, b, n in zip(c.start, c.end, c.count)}


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("dense, mask", [(True, True), (False, True), (True, False)])
def test_one_dated_pass_equals_block_after_block(seed, dense, mask, monkeypatch):
    # the closing point from pyLife's recorded indices (a running maximum) dates every cycle
    # to the block a block-by-block pass with the stack carried over gives it: exact equality
    # of each block's cycles, from and to in order, on seeded duties with repeated values;
    # the dense and the sparse histogram, the mask over the pairs and the sort
    from dipperdyn.fatigue import counting

    monkeypatch.setattr(counting, "DENSE_HISTOGRAM_CELLS", 2**22 if dense else 0)
    monkeypatch.setattr(counting, "MASK_PAIRS", 2**24 if mask else 0)
    rng = np.random.default_rng(900 + seed)
    V = int(rng.integers(2, 7))
    revs = [np.round(np.r_[0.0, rng.normal(size=int(rng.integers(3, 20))).cumsum(), 0.0] * 4) * 1e6
            for _ in range(V)]
    seq = rng.integers(0, V, size=int(rng.integers(50, 600)))
    block = int(rng.integers(1, 60))
    for residue in ("repeat", "half"):
        total, blocks = counting.count_sequence_blocks(revs, seq, block, residue)
        ref = _blocks_reference(revs, seq, block, residue)
        assert len(blocks) == len(ref)
        for got, want in zip(blocks, ref):
            assert _dated(got) == want
        assert _multiset(total) == pytest.approx(_multiset(count_sequence(revs, seq, residue)), rel=1e-12)


def test_dated_pass_closing_points():
    # the dated pass counts what chained_pass counts; the closing points never decrease, and
    # each lies outside the range of the cycle it closes
    from dipperdyn.fatigue.counting import chained_pass, dated_pass

    from dipperdyn.fatigue.counting import peak_valley

    rng = np.random.default_rng(11)
    rev = peak_valley(np.round(rng.normal(size=3000).cumsum() * 2))
    pts, closes, res = dated_pass(rev)
    cyc = rev[pts]
    c2, r2 = chained_pass(rev)
    assert np.array_equal(cyc, c2) and np.array_equal(res, r2)
    assert np.all(closes > pts.max(axis=1))
    assert np.all(np.diff(closes) >= 0) and closes.max() < len(rev)
    # a cycle's closing point lies after both of its points and leaves its range
    for (x, y), d in zip(cyc[:300].tolist(), closes[:300].tolist()):
        lo, hi = min(x, y), max(x, y)
        assert rev[d] <= lo or rev[d] >= hi
