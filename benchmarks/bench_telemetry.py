"""Benchmark and accuracy run of the telemetry identification.

Run: ``python benchmarks/bench_telemetry.py [--cycles 100] [--fleet-files 100]``. In one run:

1. **accuracy** over ``--cycles`` seeded cycles (20 Hz, 1 % effort noise, 0.1° angle noise,
   2 mm extension noise, bank densities drawn from 1200-1700 kg/m³): payload error (mean,
   spread, worst), its reported std against the observed spread, digging-force RMS error /
   peak, drive-energy error, and the friction fit of two 90 s calibration records;
2. **throughput**: cycles per second of :func:`dipperdyn.telemetry.identify` on that record in
   this process (segmentation, payload, force, energy), against a baseline measured in the same
   run: the bare cost of the model efforts (one batched RNEA) over the same samples;
3. **fleet**: ``--fleet-files`` files of 10 cycles each (1000 cycles) identified by a plain loop
   (``workers=0``), and on 1 and 2 Dask workers of dipperdyn's sweep runner (the ``identify``
   stage, chunks of 10 files; cluster start-up included); the machine's load average and its
   busy CPU fraction (``/proc/stat``) over each fleet run are recorded with it.

Writes ``docs/benchmarks/telemetry.md``, keeping its ``## History`` section.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine, write_section  # noqa: E402

import dipperdyn  # noqa: E402
from dipperdyn.telemetry import (DEFAULT_FRICTION, calibrate, calibration_record, identify,  # noqa: E402
                                 synthetic_record, write_telemetry)
from dipperdyn.telemetry.fleet import MachineSpec, identify_files  # noqa: E402


def force_rms(c, tr) -> float:
    F = np.zeros_like(tr.cutting_force)
    idx = np.searchsorted(tr.t_dig, c.dig.t - 1e-9)
    ok = (idx < tr.t_dig.size) & (np.abs(tr.t_dig[np.minimum(idx, tr.t_dig.size - 1)] - c.dig.t) < 1e-6)
    F[idx[ok]] = c.dig.force[ok]
    return float(np.sqrt(np.mean(np.sum((F - tr.cutting_force) ** 2, 1))) / np.max(np.hypot(*tr.cutting_force.T)))


def busy_jiffies() -> tuple[int, int]:
    """(busy, total) CPU jiffies of the whole machine since boot (``/proc/stat``; (0, 0) elsewhere)."""
    try:
        vals = [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    except (OSError, ValueError):
        return 0, 0
    idle = vals[3] + (vals[4] if len(vals) > 4 else 0)
    return sum(vals) - idle, sum(vals)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--fleet-files", type=int, default=100)
    args = ap.parse_args()
    shovel = dipperdyn.Shovel.from_preset()
    rng = np.random.default_rng(2026)
    dens = rng.uniform(1200.0, 1700.0, args.cycles)
    rec = synthetic_record(shovel, n_cycles=args.cycles, seed=2026, densities_kg_m3=dens)
    cal = calibrate(shovel, [calibration_record(shovel, seed=k).telemetry for k in range(2)])
    fr_err = cal.friction.vector / DEFAULT_FRICTION.vector - 1

    t0, c0 = time.perf_counter(), time.process_time()
    out = identify(rec.telemetry, shovel, cal)
    t_id, c_id = time.perf_counter() - t0, time.process_time() - c0
    t0 = time.perf_counter()
    cal.efforts(rec.telemetry.q, rec.telemetry.q * 0, rec.telemetry.q * 0)
    t_base = time.perf_counter() - t0
    found = len(out.cycles)
    truth = {round(tr.t_start_s, 3): tr for tr in rec.cycles}
    pe, sd, fe, ee = [], [], [], []
    for c in out.cycles:
        tr = min(rec.cycles, key=lambda x: abs(x.t_start_s - c.t_start_s))
        pe.append(c.payload.mass_kg / tr.payload_kg - 1)
        sd.append(c.payload.std_kg / tr.payload_kg)
        fe.append(force_rms(c, tr))
        ee.append(c.dig.dig_energy_j / tr.dig_energy_j - 1)
    pe, sd, fe, ee = (np.array(x) * 100 for x in (pe, sd, fe, ee))
    del truth

    # fleet: files of 10 cycles each
    tmp = Path(tempfile.mkdtemp(prefix="bench-telemetry-"))
    for k in range(args.fleet_files):
        r = synthetic_record(shovel, n_cycles=10, seed=k)
        write_telemetry(r.telemetry, tmp / f"log{k:04d}.parquet")
    files = sorted(tmp.glob("*.parquet"))
    spec = MachineSpec.from_calibration(("ph4100xpc", None), cal)
    fleet, results = {}, {}
    for workers in (0, 1, 2):
        load0, (b0, j0) = os.getloadavg()[0], busy_jiffies()
        t0 = time.perf_counter()
        res = identify_files(files, spec, workers=workers, chunk=10)
        dt = time.perf_counter() - t0
        b1, j1 = busy_jiffies()
        busy = (b1 - b0) / (j1 - j0) if j1 > j0 else float("nan")
        fleet[workers] = (dt, len(res.cycles), load0, os.getloadavg()[0], busy)
        results[workers] = res
    for f in files:
        f.unlink()
    os.rmdir(tmp)
    n_fleet = fleet[0][1]
    import pandas as pd

    for w in (1, 2):  # the runner's rows are the loop's, to the bit
        pd.testing.assert_frame_equal(results[w].cycles, results[0].cycles, check_exact=True)

    lines = [
        "# Telemetry identification benchmark",
        "",
        f"Machine: {machine()}; load average at the end {os.getloadavg()[0]:.1f} (the machine is shared; "
        "absolute times vary with the load, ratios less so). Written by `benchmarks/bench_telemetry.py`.",
        "",
        f"## Accuracy over {args.cycles} seeded cycles",
        "",
        "20 Hz, effort noise 1 % of each effort's RMS, angle noise 0.1°, extension noise 2 mm, bank density "
        "uniform in 1200-1700 kg/m³ (seed 2026); friction and the handle-dipper mass moments calibrated on two "
        "90 s free-motion records with the same noise.",
        "",
        "| quantity | mean | spread (std) | worst | goal |",
        "| --- | --- | --- | --- | --- |",
        f"| payload error [%] | {pe.mean():+.3f} | {pe.std():.3f} | {np.abs(pe).max():.3f} | within 1 |",
        f"| payload std reported [% of payload] | {sd.mean():.3f} | | | the observed spread |",
        f"| digging-force RMS error / peak [%] | {fe.mean():.2f} | {fe.std():.2f} | {fe.max():.2f} | within 5 |",
        f"| cycles within the goal | | | | payload {int(np.sum(np.abs(pe) < 1))}, force {int(np.sum(fe < 5))} of {found} |",
        f"| drive energy over the dig, error [%] | {ee.mean():+.2f} | {ee.std():.2f} | {np.abs(ee).max():.2f} | |",
        "",
        f"Cycles found: {found} of {args.cycles}. Friction fit errors [%]: hoist Coulomb {100 * fr_err[0]:+.2f}, "
        f"hoist viscous {100 * fr_err[1]:+.2f}, crowd Coulomb {100 * fr_err[2]:+.2f}, crowd viscous "
        f"{100 * fr_err[3]:+.2f} (goal: within 10).",
        "",
        "## Throughput",
        "",
        "| what | wall time [s] | cycles | cycles/s | ratio to baseline |",
        "| --- | --- | --- | --- | --- |",
        f"| baseline: model efforts (batched RNEA) over the record's {rec.telemetry.n} samples | {t_base:.3f} | | | 1 |",
        f"| `identify` on the {args.cycles}-cycle record, one process | {t_id:.3f} | {found} | {found / t_id:.1f} | "
        f"{t_id / t_base:.1f}x |",
        f"| the same, CPU time of this process (per core, whatever the machine's load) | {c_id:.3f} | {found} | "
        f"{found / c_id:.1f} | |",
    ]
    lines[-1:] = [lines[-1], "", "| fleet of 1000 cycles | wall time [s] | cycles | cycles/s | ratio to the loop | "
                  "load average at start / end | machine busy during the run |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for w in (0, 1, 2):
        label = "plain loop (`workers=0`)" if w == 0 else f"sweep runner, {w} Dask worker{'s' if w > 1 else ''}"
        tw, nw, la0, la1, busy = fleet[w]
        lines.append(f"| {len(files)} Parquet files, {label} | {tw:.2f} | {nw} | {nw / tw:.1f} | "
                     f"{tw / fleet[0][0]:.2f}x | {la0:.1f} / {la1:.1f} | {100 * busy:.0f} % of {os.cpu_count()} cores |")
    lines += [
        "",
        "Goal: at least 100 cycles per second per core. The fleet rows include reading the files and, "
        "for Dask, starting the cluster (worker processes importing dipperdyn and Pinocchio). The runner's "
        "rows equal the loop's to the bit (checked in the run).",
        "",
    ]
    if fleet[2][0] >= fleet[0][0]:
        la = [x for w in (0, 1, 2) for x in fleet[w][2:4]]
        busy = min(fleet[w][4] for w in (0, 1, 2))
        lines += [
            f"2 Dask workers were not faster than the loop: during the fleet runs the machine's cores were "
            f"busy {100 * busy:.0f} % of the time (`/proc/stat`, all {os.cpu_count()} cores) and its load average "
            f"{min(la):.1f}-{max(la):.1f} on {os.cpu_count()} cores. With no idle core a second worker process "
            "adds no CPU: it shares what this run gets with the first worker (and with the scheduler and nanny "
            "processes), while the cluster start-up (worker processes importing dipperdyn, Pinocchio, pandas) "
            "and the runner's per-point work (a staging directory and Parquet files per chunk of 10 files) come "
            "on top. A speed-up needs idle cores.",
            "",
        ]
    old_page = (Path(__file__).resolve().parents[1] / "docs" / "benchmarks" / "telemetry.md")
    if old_page.exists() and "## History" in old_page.read_text(encoding="utf-8"):
        text = old_page.read_text(encoding="utf-8")
        lines += ["", text[text.index("## History"):].rstrip(), ""]
    path = write_section("telemetry", "\n".join(lines))
    print("\n".join(lines))
    print(f"wrote {path}")
    assert n_fleet == fleet[1][1] == fleet[2][1]


if __name__ == "__main__":
    main()
