"""The main job: one command from the preset to a self-contained HTML report.

``dipperdyn report`` runs kinematics -> dig cycle -> dipper stress -> SIF -> life and writes
``DIR/index.html`` (figures embedded as base64 PNG, no network), the figures as PNG files,
``DIR/dig_cycle.csv``, the stress outputs, ``DIR/life.json`` and ``DIR/comparison.csv`` (the
"dissertation vs dipperdyn" table). Every dipperdyn number in the comparison table is read from
a computed result object; the dissertation's numbers are quoted with their section.
"""

from __future__ import annotations

import base64
import html
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import DipperdynError

__all__ = ["ReportResult", "Comparison", "run_report"]


@dataclass(frozen=True)
class Comparison:
    """One row of the "dissertation vs dipperdyn" table."""

    quantity: str
    dissertation: str
    dipperdyn: float | str
    unit: str
    source: str
    note: str = ""


@dataclass(frozen=True)
class ReportResult:
    """What :func:`run_report` produced: paths, the section titles and the comparison rows."""

    index: Path
    sections: tuple[str, ...]
    figures: tuple[Path, ...]
    comparisons: tuple[Comparison, ...]
    timings: dict[str, float] = field(default_factory=dict)


class _Page:
    def __init__(self, out: Path):
        self.out = out
        self.fig_dir = out / "figures"
        self.fig_dir.mkdir(parents=True, exist_ok=True)
        self.parts: list[str] = []
        self.sections: list[str] = []
        self.figures: list[Path] = []

    def section(self, title: str) -> None:
        self.parts.append(f'<h2 id="s{len(self.sections)}">{html.escape(title)}</h2>')
        self.sections.append(title)

    def p(self, text: str) -> None:
        self.parts.append(f"<p>{text}</p>")

    def figure(self, path: Path, caption: str) -> None:
        path = Path(path)
        self.figures.append(path)
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        self.parts.append(
            f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}"/>'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )

    def save_figure(self, fig, name: str, caption: str) -> Path:
        """Save a matplotlib figure as ``figures/<name>`` (PNG), close it and embed it."""
        import matplotlib.pyplot as plt

        fig.tight_layout()
        path = self.fig_dir / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        self.figure(path, caption)
        return path

    def table(self, header: list[str], rows: list[list[Any]], cls: str = "") -> None:
        def fmt(v: Any) -> str:
            if isinstance(v, float):
                if not math.isfinite(v):
                    return "n/a"
                return f"{v:.4g}"
            return html.escape(str(v))

        head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
        body = "".join("<tr>" + "".join(f"<td>{fmt(c)}</td>" for c in r) + "</tr>" for r in rows)
        self.parts.append(f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>')

    def write(self, title: str) -> Path:
        toc = "".join(
            f'<li><a href="#s{i}">{html.escape(t)}</a></li>' for i, t in enumerate(self.sections)
        )
        css = (
            "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.45}"
            "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;"
            "text-align:left}th{background:#eee}figure{margin:1em 0}img{max-width:100%}"
            "figcaption{font-size:90%;color:#555}.warn{color:#a00}"
        )
        doc = (
            f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{css}</style></head><body><h1>{html.escape(title)}</h1><ol>{toc}</ol>"
            + "".join(self.parts)
            + "</body></html>"
        )
        path = self.out / "index.html"
        path.write_text(doc, encoding="utf-8")
        return path


# ------------------------------------------------------------------------------------------
# Dissertation numbers quoted in the comparison table (value, section)
# ------------------------------------------------------------------------------------------
DISS = {
    "zelenin_check_kN": (45.6, "5.2.2: Zelenin force when the dipper is horizontal (t = 1.52 s)"),
    "cutting_peak_time_s": (2.5, "7.1.1: digging resistive forces peak at about 2.5 s"),
    "ft_exceeds_fn_s": (2.0, "7.1.1: F_t exceeds F_n from about 2 s"),
    "hoist_peak_time_s": (2.1, "7.1.2: maximum hoist torque at about 2.1 s"),
    "rated_payload_t": (100.0, "6.3.2: payload capped at the rated 100 t"),
    "max_stress_range_MPa": ("151-282", "7.2: maximum von Mises over the material/C0 series"),
    "teeth_stress_MPa": ("1.2-4.5", "7.2: teeth stress range"),
    "bottom_over_side": ("about 2/3", "7.2: bottom plate stress relative to the side wall"),
    "life_50mm_days": (38.0, "7.3.3: crack V from 50 mm to the 100 mm critical length"),
    "life_75mm_days": (16.0, "7.3.3: crack V from 75 mm to 100 mm"),
    "cycles_per_day": (2800.0, "7.3.2: digging cycles per day"),
    "critical_length_mm": (100.0, "7.3.3: critical crack length for cracks I-V"),
}


def run_report(
    shovel,
    out_dir: Path | str,
    material: str = "base",
    c0: float = 10.0,
    crack: str = "V",
    a0: float = 0.05,
    a_critical: float | None = None,
    mesh_size: float | None = None,
    cycles_per_day: float = 2800.0,
    paris: tuple[float, float] = (5.89e-12, 3.27),
    dt: float = 1e-3,
    stress_steps: int = 61,
    progress: bool = True,
    n_monte_carlo: int = 20_000,
    p_limit: float = 1e-3,
    submodel: bool = False,
) -> ReportResult:
    """Run the whole chain on ``shovel`` and write ``out_dir/index.html``.

    Args:
        shovel: a :class:`~dipperdyn.Shovel`.
        out_dir: output directory (created).
        material, c0: digging material name/TOML and Zelenin C0.
        crack: crack preset name (I-IX) for the life section; ``a0`` its size on inspection [m].
        a_critical: critical size [m]; default from K_max = K_IC.
        mesh_size: in-plane element size of the dipper mesh [m] (default: the stress stage's).
        cycles_per_day: dig cycles per day; ``paris`` = (C [(m/cycle)/(MPa·√m)^m], m).
        stress_steps: number of dig instants evaluated by the stress stage (superposition).
        n_monte_carlo, p_limit: samples and failure-probability limit of the inspection interval.
        submodel: also put the crack (preset size) in FE submodels of the dig's stress solution
            at its site (:func:`~dipperdyn.crack_sites.site_submodel`, about 1-2 minutes) and
            compare K_I there with Newman-Raju on the linearized stress range.

    Example (coarse mesh and few instants, about 20 s):

    >>> import tempfile, dipperdyn
    >>> out = tempfile.mkdtemp()
    >>> res = dipperdyn.run_report(dipperdyn.Shovel.from_preset(), out, mesh_size=0.45, stress_steps=3,
    ...                            dt=0.01, n_monte_carlo=2000, progress=False)
    >>> res.index.name, "Dissertation vs dipperdyn" in res.sections
    ('index.html', True)
    """
    from tqdm.auto import tqdm

    from . import plots
    from . import trajectory as T
    from .dynamics import dig_cycle
    from .fracture.life import check_cycles_per_day

    cycles_per_day = check_cycles_per_day(cycles_per_day, "run_report")  # before any work
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    page = _Page(out)
    comps: list[Comparison] = []
    timings: dict[str, float] = {}
    stages = ["kinematics", "dig cycle", "stress", "stress intensity", "life", "report"]
    bar = tqdm(total=len(stages), desc="dipperdyn report", disable=not progress, unit="stage")

    def step(name: str):
        bar.set_postfix_str(name)
        timings[name] = time.perf_counter()

    def done(name: str):
        timings[name] = time.perf_counter() - timings[name]
        bar.update(1)

    p = shovel.params
    # 1. inputs -----------------------------------------------------------------------
    page.section("Machine and material inputs")
    from .materials import load_material

    mat = load_material(material)
    rows = [
        ["machine", p.name, ""],
        ["saddle length a1", p.saddle_length, "m"],
        ["handle-end to lip a2", p.dipper_length, "m"],
        ["dipper angle beta", math.degrees(p.dipper_angle), "deg"],
        ["masses saddle / handle / dipper", f"{p.saddle_mass:.0f} / {p.handle_mass:.0f} / {p.dipper_mass:.0f}", "kg"],
        ["dipper inner width / capacity", f"{p.dipper_width:g} / {p.dipper_capacity:g}", "m / m³"],
        ["rated payload", p.rated_payload / 1e3, "t"],
        ["bench height / face angle", f"{p.bench_height:g} / {math.degrees(p.bench_face_angle):.1f}", "m / deg"],
        ["material", mat.name, ""],
        ["density", mat.density, "kg/m³"],
        ["Zelenin C0", c0, "blows"],
    ]
    page.table(["input", "value", "unit"], rows)

    # 2. kinematics ----------------------------------------------------------------------
    step("kinematics")
    traj = T.default_dig(p, dt=dt)
    jt = shovel.joint_motion(traj)
    page.section("Trajectory and joint motions")
    page.figure(plots.plot_kinematics(shovel, traj, jt, page.fig_dir / "kinematics.png"),
                "Dig trajectory over the bench (front end drawn at five instants); saddle angle and handle extension.")
    done("kinematics")

    # 3. dig cycle -----------------------------------------------------------------------
    step("dig cycle")
    cycle = dig_cycle(shovel, material=mat, c0=c0, trajectory=traj)
    cycle.to_csv(out / "dig_cycle.csv")
    summ = cycle.summary()
    page.section("Digging forces")
    page.figure(plots.plot_forces(cycle, page.fig_dir / "forces.png"),
                "Cutting resistance and its components on the dipper; payload and dipper weights.")
    page.section("Hoist torque and crowd force")
    page.figure(plots.plot_hoist_crowd(cycle, page.fig_dir / "hoist_crowd.png"),
                "Joint efforts from Pinocchio RNEA with the digging loads as external forces.")
    page.table(
        ["result", "value", "unit"],
        [
            ["peak hoist torque", summ["hoist_torque_peak"] / 1e6, "MN·m"],
            ["time of peak hoist torque", summ["hoist_torque_peak_time"], "s"],
            ["peak |crowd force|", abs(summ["crowd_force_peak"]) / 1e3, "kN"],
            ["final payload", summ["payload_mass_final"] / 1e3, "t"],
            ["payload capped at rated", str(summ["payload_capped_any"]), ""],
        ],
    )
    i152 = int(np.argmin(np.abs(cycle.t - 1.52)))
    comps.append(Comparison("cutting resistance at t = 1.52 s", f"{DISS['zelenin_check_kN'][0]}",
                            float(cycle.cutting_resistance[i152] / 1e3), "kN", DISS["zelenin_check_kN"][1],
                            "depth of cut defined differently, see docs/digging.md"))
    ic = int(np.argmax(cycle.cutting_resistance))
    comps.append(Comparison("time of peak cutting resistance", f"{DISS['cutting_peak_time_s'][0]}",
                            float(cycle.t[ic]), "s", DISS["cutting_peak_time_s"][1]))
    cross = np.flatnonzero(np.abs(cycle.cutting_tangential) > np.abs(cycle.cutting_normal))
    comps.append(Comparison("first time |F_t| > |F_n|", f"{DISS['ft_exceeds_fn_s'][0]}",
                            float(cycle.t[cross[0]]) if cross.size else float("nan"), "s", DISS["ft_exceeds_fn_s"][1]))
    comps.append(Comparison("time of peak hoist torque", f"{DISS['hoist_peak_time_s'][0]}",
                            summ["hoist_torque_peak_time"], "s", DISS["hoist_peak_time_s"][1]))
    comps.append(Comparison("final payload", f"{DISS['rated_payload_t'][0]} (cap)",
                            summ["payload_mass_final"] / 1e3, "t", DISS["rated_payload_t"][1]))
    done("dig cycle")

    # 4. stress --------------------------------------------------------------------------
    step("stress")
    site_stress, plate_t = _stress_section(page, comps, cycle, mesh_size, stress_steps, out, crack, progress,
                                           submodel)
    done("stress")

    # 5. SIF -----------------------------------------------------------------------------
    step("stress intensity")
    dk = _sif_section(page, crack, site_stress, plate_t)
    done("stress intensity")

    # 6. life ----------------------------------------------------------------------------
    step("life")
    _life_section(page, comps, crack, dk, a0, a_critical, cycles_per_day, paris, n_monte_carlo, p_limit, out)
    done("life")

    # 7. comparison + write --------------------------------------------------------------
    step("report")
    page.section("Dissertation vs dipperdyn")
    page.p("Every dipperdyn value below is read from the results computed above for this run.")
    page.table(["quantity", "dissertation", "dipperdyn", "unit", "dissertation source", "note"],
               [[c.quantity, c.dissertation, c.dipperdyn, c.unit, c.source, c.note] for c in comps], cls="comparison")
    import pandas as pd

    pd.DataFrame([c.__dict__ for c in comps]).to_csv(out / "comparison.csv", index=False)
    index = page.write(f"dipperdyn report: {p.name}, {mat.name}, crack {crack}")
    done("report")
    bar.close()
    return ReportResult(index, tuple(page.sections), tuple(page.figures), tuple(comps), timings)


def _sif_section(page: _Page, crack: str, site_stress, plate_thickness: float | None = None):
    """SIF vs crack length for the chosen crack (Newman-Raju with the site stress range), in a
    plate of the finite-element dipper's thickness."""
    import dataclasses

    import matplotlib.pyplot as plt

    from .fracture import crack_preset, delta_k_for
    from .fracture.series import series_sizes

    cr = crack_preset(crack)
    if plate_thickness is not None and abs(plate_thickness - cr.thickness) > 1e-9:
        cr = dataclasses.replace(cr, thickness=float(plate_thickness))
    opts = {} if site_stress is None else {"stress": site_stress}
    dk = delta_k_for(cr, "newman-raju", **opts)
    page.section(f"Stress intensity factor vs crack length (crack {cr.name})")
    st = site_stress
    page.p(
        f"Crack {html.escape(cr.name)} on the {html.escape(cr.component)} (t = {cr.thickness * 1e3:.0f} mm), "
        f"{html.escape(cr.orientation)}; semi-elliptical surface crack with depth a = {cr.aspect:g}·c; "
        f"Newman-Raju (1981) with membrane stress range {st.membrane / 1e6:.1f} MPa and bending "
        f"{st.bending / 1e6:.1f} MPa ({html.escape(st.source)})."
    )
    c = np.linspace(series_sizes(cr)[0], min(0.1, dk.max_size), 60)
    k_d = delta_k_for(cr, "newman-raju", points="deepest", **opts)(c)
    k_s = delta_k_for(cr, "newman-raju", points="surface", **opts)(c)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(c * 1e3, k_d, label="deepest point (phi = 90°)")
    ax.plot(c * 1e3, k_s, label="surface point (phi = 0°)")
    ax.set_xlabel("crack length c [mm]")
    ax.set_ylabel("ΔK [MPa·√m]")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"SIF range, crack {cr.name}")
    page.save_figure(fig, "sif.png", "Stress-intensity range along the crack series (like Diss. Figures 7.19-7.21).")
    return dk


def _life_section(page, comps, crack, dk, a0, a_critical, cycles_per_day, paris, n_mc, p_limit, out):
    import matplotlib.pyplot as plt

    from .fracture import K_IC_DEFAULT, critical_size_kic, growth_curve, monte_carlo_life, paris_life
    from .fracture.seed import PRINTED_DAYS

    C, m = paris
    a_max = float(dk.max_size)
    if a_critical is None:
        try:
            a_c = critical_size_kic(dk, K_IC_DEFAULT, a0, a_max)
            crit_src = f"K_max = K_IC = {K_IC_DEFAULT:g} MPa·√m"
        except DipperdynError:
            a_c = a_max
            crit_src = f"K_IC not reached below the Newman-Raju validity limit; limit {a_max * 1e3:.0f} mm used"
    else:
        a_c, crit_src = float(a_critical), "given by the user"
    if a0 >= a_c:
        raise DipperdynError(f"initial crack size {a0 * 1e3:.1f} mm is not below the critical size {a_c * 1e3:.1f} mm")
    life = paris_life(dk, a0, a_c, C, m)
    days = life.cycles / cycles_per_day
    gc = growth_curve(dk, a0, a_c, C, m, cycles_per_day=cycles_per_day)
    page.section("Crack growth and remaining life")
    page.p(
        f"Paris law da/dN = C·ΔK^m with C = {C:.3g} (m/cycle)/(MPa·√m)^m and m = {m:g} (Diss. (7.14)); "
        f"{cycles_per_day:g} cycles per day. Critical size {a_c * 1e3:.1f} mm ({html.escape(crit_src)}). "
        f"From a = {a0 * 1e3:.1f} mm: <b>{life.cycles:.3g} cycles = {days:.1f} days</b>."
    )
    sizes = np.linspace(a0, a_c, 12)[:-1]
    lives = [paris_life(dk, float(s), a_c, C, m).cycles / cycles_per_day for s in sizes]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    axes[0].plot(gc.days, gc.a * 1e3)
    axes[0].set_xlabel("days")
    axes[0].set_ylabel("crack length c [mm]")
    axes[0].set_title("crack growth a(N)")
    axes[0].grid(alpha=0.3)
    axes[1].plot(np.asarray(sizes) * 1e3, lives, "o-")
    axes[1].set_xlabel("crack length on inspection [mm]")
    axes[1].set_ylabel("remaining life [days]")
    axes[1].set_title("remaining life vs initial size")
    axes[1].grid(alpha=0.3)
    page.save_figure(fig, "life.png", "Crack-growth curve and remaining life vs crack size on inspection (like Figures 7.22-7.25).")
    gc.to_dataframe().to_csv(out / "life.csv", index=False)
    # Inspection interval: Monte Carlo over C, K_IC and the measured size.
    mc = monte_carlo_life(dk, a0, n=n_mc, seed=0, C_median=C, m_mean=m, size_sd=0.1 * a0,
                          a_critical=a_critical, cycles_per_day=cycles_per_day, a_max=a_max)
    interval = mc.inspection_interval(p_limit)
    page.section("Inspection interval recommendation")
    page.p(
        f"Monte Carlo ({n_mc} seeded samples): log10 C ~ N(log10 {C:.3g}, 0.2), K_IC ~ N({K_IC_DEFAULT:g}, 15) "
        f"MPa·√m, measured size ± 10 % (1 s.d.). Median life {np.median(mc.days):.1f} days; "
        f"P(failure within 7 days) = {mc.probability_of_failure(7.0):.2%}. "
        f"<b>Inspect this crack at least every {interval:.1f} days</b> to keep the probability of reaching the "
        f"critical size before the next inspection below {p_limit:g}."
    )
    (out / "life.json").write_text(json.dumps({
        "crack": crack, "cycles": life.cycles, "days": days, "a_initial_m": a0, "a_critical_m": a_c,
        "sif_source": "newman-raju", "inspection_interval_days": interval, "p_limit": p_limit,
    }, indent=2))
    # Comparisons with section 7.3.3 (crack V, 50 and 75 mm to 100 mm).
    if crack.upper() == "V":
        for a_start, key in ((0.05, "life_50mm_days"), (0.075, "life_75mm_days")):
            if a_start < min(0.1, a_max):
                d = paris_life(dk, a_start, min(0.1, a_max), C, m).cycles / cycles_per_day
                comps.append(Comparison(f"crack V life {a_start * 1e3:.0f} mm -> 100 mm", f"{PRINTED_DAYS['from_50mm' if a_start == 0.05 else 'from_75mm']:g}",
                                        float(d), "days", DISS[key][1], "Newman-Raju with this run's site stress; see docs/fracture.md"))
    comps.append(Comparison("critical crack length", f"{DISS['critical_length_mm'][0]:g}", a_c * 1e3, "mm",
                            DISS["critical_length_mm"][1], crit_src))


def _stress_section(page, comps, cycle, mesh_size, stress_steps, out, crack, progress, submodel=False):
    """Dipper stress at peak (picture + VTU), per-component distributions, history; returns the
    crack-site stress range for the SIF stage."""
    import matplotlib.pyplot as plt

    from .crack_sites import site_stress_history, site_stress_range
    from .fracture import crack_preset
    from .stress.dig_stress import dig_stress

    kw = {} if mesh_size is None else {"mesh_size": mesh_size}
    res = dig_stress(cycle, steps=stress_steps, progress=progress, **kw)
    paths = res.write(out / "stress", plots=True, title=f"{cycle.params.name}, {cycle.material.name}:")
    page.section("Dipper stress at peak")
    peak, tpk = res.peak("dipper")
    page.p(
        f"SfePy, quadratic hexahedra, {res.model.n_dof} DOFs; linear quasi-static, one factorization and "
        f"{res.coefficients.shape[1]} unit load cases, {len(res.t)} dig instants by superposition. "
        f"Peak von Mises {peak / 1e6:.0f} MPa at t = {tpk:.2f} s (yield {res.yield_strength / 1e6:.0f} MPa). "
        f"ParaView file: <code>stress/dipper_peak.vtu</code>."
    )
    page.figure(paths["contour"], "Von Mises stress on the dipper at the peak instant (like Diss. Figures 5.17, 7.3, 7.4).")
    page.section("Stress per component")
    rows = res.summary_rows()
    page.table(["component", "max von Mises [MPa]", "time of max [s]", "p25 [MPa]", "p50 [MPa]", "p75 [MPa]", "max/yield",
                "membrane + bending max [MPa]"],
               [[r["component"], r["max_von_mises_mpa"], r["time_of_max_s"], r["p25_mpa"], r["p50_mpa"], r["p75_mpa"], r["yield_ratio"],
                 r["max_linearized_mpa"]]  # NaN (solid blocks) prints as n/a
                for r in rows])
    page.p(
        "Raw maxima include the re-entrant corners of the plate junctions, which have no mesh-independent "
        "limit; the membrane + bending column is the stress linearized through each plate's thickness "
        "(ASME VIII-2 Annex 5-A), which converges under mesh refinement (docs/stress.md)."
    )
    stats = []
    for r in rows:
        q1, med, q3 = r["p25_mpa"], r["p50_mpa"], r["p75_mpa"]
        stats.append({"label": r["component"], "q1": q1, "med": med, "q3": q3,
                      "whislo": max(q1 - 1.5 * (q3 - q1), 0.0), "whishi": r["max_von_mises_mpa"], "fliers": []})
    fig, ax = plt.subplots(figsize=(10, 4.2))
    ax.bxp(stats, showfliers=False)
    ax.axhline(res.yield_strength / 1e6, color="C3", ls="--", lw=1, label="yield")
    ax.set_ylabel("von Mises [MPa]")
    ax.set_title("per-cell peak von Mises over the dig: box p25-p75, line median, upper whisker max")
    ax.tick_params(axis="x", rotation=20)
    ax.legend()
    page.save_figure(fig, "stress_components.png", "Stress distributions per component (like Diss. Figures 7.6-7.9).")
    page.figure(paths["history_png"], "Maximum von Mises stress per component through the dig (like Diss. Figure 7.5).")
    comp = {r["component"]: r["max_von_mises_mpa"] for r in rows}
    side = max(comp.get("side_wall_left", 0.0), comp.get("side_wall_right", 0.0))
    comps.append(Comparison("max von Mises, whole dipper", DISS["max_stress_range_MPa"][0], comp["dipper"], "MPa",
                            DISS["max_stress_range_MPa"][1], "this run's material and C0"))
    comps.append(Comparison("max von Mises, teeth", DISS["teeth_stress_MPa"][0], comp.get("teeth", float("nan")), "MPa",
                            DISS["teeth_stress_MPa"][1], "teeth carry the cutting force, see docs/stress.md"))
    comps.append(Comparison("bottom plate / side wall max stress", DISS["bottom_over_side"][0],
                            comp.get("bottom_plate", float("nan")) / side if side > 0 else float("nan"), "-",
                            DISS["bottom_over_side"][1]))
    cr = crack_preset(crack)
    h = site_stress_history(res, cr)
    st = site_stress_range(res, cr)
    page.p(
        f"Crack {html.escape(cr.name)} site {list(cr.site)} m (tip frame) on {h.component}: crack-opening stress "
        f"linearized through t = {h.thickness * 1e3:.0f} mm from {h.n_points} quadrature points; range over the dig: "
        f"membrane {st.membrane / 1e6:.1f} MPa, bending {st.bending / 1e6:.1f} MPa."
    )
    if st.membrane + st.bending <= 0:
        raise DipperdynError(
            f"crack {cr.name}: the crack-opening stress at its site is never tensile in this dig, so it does not "
            f"grow; choose another crack with --crack"
        )
    if submodel:
        _submodel_paragraph(page, res, cr, st)
    return st, h.thickness


def _submodel_paragraph(page, res, cr, st) -> None:
    """K_I at the crack site from FE submodels of the dig (preset crack size), against
    Newman-Raju with the linearized range; a site where the flat submodel does not fit is
    reported, not fatal."""
    import matplotlib.pyplot as plt

    from .crack_sites import site_submodel
    from .errors import CrackError
    from .fracture.newman_raju import newman_raju

    try:
        s = site_submodel(res, cr)
    except CrackError as exc:
        page.p(f"FE submodel at the crack site: not run ({html.escape(str(exc))}).")
        return
    nr = newman_raju(s.a, s.c, s.thickness, cr.b, np.pi / 2, sigma_t=st.membrane, sigma_b=st.bending)
    page.p(
        f"FE submodel at the crack site (a = {s.a * 1e3:.1f} mm, c = {s.c * 1e3:.1f} mm, block half extent "
        f"{s.at_max.geometry['W'] * 1e3:.0f} mm, interaction integral): K_I at the deepest point "
        f"{s.at_max.k_deepest / 1e6:.3f} MPa√m at {s.t_max:.2f} s and {s.at_min.k_deepest / 1e6:.3f} MPa√m at "
        f"{s.t_min:.2f} s, so ΔK = {s.delta_k_deepest / 1e6:.3f} MPa√m (a closed crack counts as zero); "
        f"Newman-Raju with the linearized range gives {nr / 1e6:.3f} MPa√m "
        f"({100 * (s.delta_k_deepest / nr - 1):+.1f} %). Domain spread {100 * s.at_max.domain_spread:.2f} %."
    )
    fig, ax = plt.subplots(figsize=(7, 3.6))
    deg = np.rad2deg(s.at_max.phi)
    ax.plot(deg, s.at_max.K_I / 1e6, "o-", label=f"K_I at {s.t_max:.2f} s (most tensile)")
    ax.plot(deg, s.at_min.K_I / 1e6, "s-", label=f"K_I at {s.t_min:.2f} s (least tensile)")
    ax.axhline(nr / 1e6, color="C3", ls="--", lw=1, label="Newman-Raju ΔK, deepest point")
    ax.set_xlabel("parametric angle φ [deg] (90 = deepest point)")
    ax.set_ylabel("K_I [MPa√m]")
    ax.legend(fontsize=8)
    page.save_figure(fig, "submodel_k.png", f"K_I along the front of crack {html.escape(cr.name)} from the FE submodels.")
