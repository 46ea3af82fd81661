"""Benchmark: one year of duty (2800 cycles/day x 365 days = 1.02e6 cycles) from stress
histories to damage and crack growth at 10 sites, against a plain-Python loop.

Run: ``python benchmarks/bench_fatigue.py``; writes ``docs/benchmarks/fatigue.md``.

Inputs: the shipped duty's 18 representative digs (dynamics stage, all four phases); the
stress history of each of 10 sites is a seeded linear combination of the cycle's loads
(payload weight, side-wall thrust, cutting force components, inertia), scaled to 20-150 MPa
ranges: the same structure as the unit-case maps of the stress stage (linear in the loads),
without the finite-element model, so the benchmark times the fatigue stages alone.

Fast path: :func:`dipperdyn.fatigue.assess` with its defaults (rainflow of the whole
sequence in order, dated by day; Miner sums; growth from 10 mm to critical day by day in
sequence order), and beside it the per-cycle count (``counting="cycle"``). Baseline: the whole history of a period concatenated, counted
point by point by ``rainflow.extract_cycles`` (pure Python), a Python loop summing Miner
damage, and a Python loop growing the crack cycle by cycle over the counted cycles; it is run
for one site over ``BASE_DAYS`` days and scaled linearly (its cost is linear in the cycles)
to 10 sites x 365 days.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, write_section  # noqa: E402

import dipperdyn  # noqa: E402
from dipperdyn.fatigue import FatigueOptions, assess  # noqa: E402
from dipperdyn.fatigue.duty import draw_sequence, load_duty, variants  # noqa: E402
from dipperdyn.fatigue.growth import newman_raju_unit_sif  # noqa: E402
from dipperdyn.fatigue.histories import DutyHistories, SiteHistory, variant_cycle  # noqa: E402
from dipperdyn.fatigue.sn import sn_curve  # noqa: E402
from dipperdyn.fracture.crack import crack_preset  # noqa: E402

SITES = ("I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "rep-bottom")
BASE_DAYS = 1


def loads(pc) -> np.ndarray:
    """(n, 6) load features of a phase cycle [N, N, N, N, m/s², rad/s²]."""
    g = 9.81
    return np.c_[pc.payload_mass * g, pc.side_wall_force, pc.cutting_tangential, pc.cutting_normal,
                 pc.tip_acceleration[:, 1], pc.a[:, 0]]


def build():
    shovel = dipperdyn.Shovel.from_preset()
    duty = load_duty()
    vs = variants(duty)
    cycles = [variant_cycle(shovel, v, duty) for v in vs]
    X = [loads(c) for c in cycles]
    scale = np.max(np.abs(np.vstack(X)), axis=0)
    scale[scale == 0] = 1.0  # a load the duty never applies (e.g. no side-wall thrust): weight 0 times 0
    rng = np.random.default_rng(17)
    sites = []
    for name in SITES:
        cr = crack_preset(name)
        w = rng.normal(size=6) * np.array([1.0, 0.6, 0.5, 0.5, 0.2, 0.2]) / scale
        peak = max(np.ptp(x @ w) for x in X)
        w *= rng.uniform(20e6, 150e6) / peak
        mem = tuple(x @ w for x in X)
        ben = tuple(0.3 * m for m in mem)
        sites.append(SiteHistory(cr.name, mem, ben, cr.thickness, "IIW:FAT90", cr))
    dh = DutyHistories(tuple(vs), tuple(c.phase for c in cycles), tuple(sites))
    seq = draw_sequence([v.weight for v in vs], duty.n_cycles, duty.seed)
    return duty, dh, seq


def baseline(site, dh, seq, opts, a_crit) -> tuple[float, float, int, dict]:
    """Plain-Python chain on one site over ``seq``: (damage, crack size after seq [m], cycles,
    time of each part [s])."""
    import rainflow

    t0 = time.perf_counter()
    hist = []
    for v in seq.tolist():
        hist.extend((np.asarray(site.membrane[v]) + np.asarray(site.bending[v])).tolist())
    curve = sn_curve(site.detail, site.thickness)
    sref, nref, m1, nk, m2 = curve.delta_sigma_ref, curve.n_ref, curve.m1, curve.n_knee, curve.m2
    sk = curve.delta_sigma_knee
    k_unit = newman_raju_unit_sif(site.crack)
    C, m, gam = opts.paris_C, opts.paris_m, opts.walker_gamma
    d, c, n = 0.0, opts.detectable_c, 0
    cycles = list(rainflow.extract_cycles(hist))
    t1 = time.perf_counter()
    for rng_, mean, count, i0, i1 in cycles:
        n += 1
        if rng_ > 0:
            d += count / (nref * (sref / rng_) ** m1 if rng_ >= sk else nk * (sk / rng_) ** m2)
    t2 = time.perf_counter()
    for rng_, mean, count, i0, i1 in cycles:
        hi, lo = max(hist[i0], hist[i1]), min(hist[i0], hist[i1])
        if hi > 0 and c < a_crit:  # bending is 0.3 x membrane: surface = 1.3 membrane
            f = 1.0 if lo > 0 else 0.0
            dm = (hi - f * lo) / 1.3
            kk = k_unit(c)
            dk = max(dm * (kk[0, 0] + 0.3 * kk[1, 0]), dm * (kk[2, 0] + 0.3 * kk[3, 0])) / 1e6
            R = max(lo, 0.0) / hi
            c += count * C * (dk / (1.0 - R) ** (1.0 - gam)) ** m
    t3 = time.perf_counter()
    return d, c, n, {"history + counting": t1 - t0, "Miner loop": t2 - t1, "growth loop": t3 - t2}


def main() -> None:
    t0 = time.perf_counter()
    duty, dh, seq = build()
    t_build = time.perf_counter() - t0
    opts = FatigueOptions(cycles_per_day=duty.cycles_per_day)  # the defaults: whole sequence
    # cache=False throughout: the computation is timed, not the read-back of the cached counts
    assess(DutyHistories(dh.variants, dh.phase, dh.sites[:1]), seq[:3000], opts, cache=False)  # warm-up
    times = []
    for _ in range(3):
        t = time.perf_counter()
        res_seq = assess(dh, seq, opts, cache=False)
        times.append(time.perf_counter() - t)
    t_seq = float(np.median(times))
    t = time.perf_counter()
    res = assess(dh, seq, FatigueOptions(cycles_per_day=duty.cycles_per_day, counting="cycle"), cache=False)
    t_fast = time.perf_counter() - t
    n_base = int(BASE_DAYS * duty.cycles_per_day)
    sub = seq[:n_base]
    s0 = dh.sites[4]  # site V
    a_crit = res_seq.sites[4].a_critical
    t = time.perf_counter()
    d_base, c_base, n_counted, parts = baseline(s0, dh, sub, opts, a_crit)
    t_base = time.perf_counter() - t
    t_base_year = t_base * (len(seq) / n_base) * len(dh.sites)
    sub_res = assess(DutyHistories(dh.variants, dh.phase, (s0,)), sub,
                     FatigueOptions(cycles_per_day=duty.cycles_per_day, counting="sequence"),
                     cache=False).sites[0]
    d_fast_sub = sub_res.damage_per_day * BASE_DAYS
    rows = "\n".join(
        f"| {q.name} | {q.equivalent_range / 1e6:.1f} | {q.damage_per_day:.3g} | {q.days_to_initiation:.4g} | "
        f"{(q.days_to_failure or float('nan')):.4g} | {q.damage_per_day / s.damage_per_day:.4f} | "
        f"{(q.days_to_failure or float('nan')) / (s.days_to_failure or float('nan')):.4f} |"
        for s, q in zip(res.sites, res_seq.sites))
    text = f"""# Fatigue benchmark

`benchmarks/bench_fatigue.py`, {machine()} (shared machine: absolute times vary, the ratio
less). One year of the shipped duty: {len(seq)} cycles drawn from {len(dh.variants)}
representative digs (all four phases from the dynamics stage, {t_build:.1f} s including the
{len(dh.variants)} dig cycles), stress histories at {len(dh.sites)} sites linear in the loads
(see the script's docstring), from the histories to damage per day, days to initiation and
days from a 10 mm crack to critical.

| path | time [s] | ratio to baseline |
| --- | --- | --- |
| plain-Python loop (rainflow.extract_cycles on the whole history, Miner loop, cycle-by-cycle growth), measured on 1 site x {BASE_DAYS} days ({n_counted} counted cycles, {t_base:.1f} s), scaled to 10 sites x 365 days | {t_base_year:.1f} | 1 |
| `dipperdyn.fatigue.assess`, defaults (rainflow of the whole year in order: one pass of pyLife's four-point loop over the chained residues, each cycle dated by the day it closes; Miner sums; growth day by day in order), 10 sites x 1 year, median of 3 | {t_seq:.2f} | {t_seq / t_base_year:.2e} |
| `dipperdyn.fatigue.assess`, `counting="cycle"` (each cycle of duty counted on its own, integrated growth), 10 sites x 1 year, once | {t_fast:.2f} | {t_fast / t_base_year:.2e} |

Baseline parts on its period: {", ".join(f"{k} {v:.1f} s" for k, v in parts.items())} (the
growth loop evaluates Newman-Raju once per counted cycle; the counting alone, scaled to the
year at 10 sites, is {parts["history + counting"] * len(seq) / n_base * len(dh.sites):.0f} s).

Goal: under 30 s for the year at 10 sites: whole-sequence count (the default)
**{'met' if t_seq < 30 else 'not met'}** ({t_seq:.2f} s); per-cycle count
**{'met' if t_fast < 30 else 'not met'}** ({t_fast:.2f} s).

Check on the baseline's period (site V, {BASE_DAYS} days): Miner damage of the plain loop
{d_base:.5g}, of `assess` counting the same sequence in order {d_fast_sub:.5g}
(ratio {d_fast_sub / d_base:.6f}; the loop counts the final residue as half cycles, `assess`
closes it by repetition). Crack after {BASE_DAYS} days from 10 mm: loop {c_base * 1e3:.6f} mm,
`assess` (growth in sequence order) {np.interp(BASE_DAYS, sub_res.growth.t_days, sub_res.growth.c) * 1e3:.6f} mm.

Whole-sequence count (the default) below; the last two columns are the whole-sequence count
over the per-cycle count (damage per day, days to failure).

| site | Δσ_eq [MPa] | damage per day | days to initiation | days to failure | damage seq/cycle | failure days seq/cycle |
| --- | --- | --- | --- | --- | --- | --- |
{rows}
"""
    print(text)
    write_section("fatigue", text)


if __name__ == "__main__":
    main()
