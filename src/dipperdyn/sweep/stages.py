"""Stage adapters: what a sweep point computes.

A stage is an object with

* ``name`` and ``inputs`` (``{name: Input(kind, default)}``): the inputs a sweep may vary or
  fix besides the :class:`~dipperdyn.ShovelParams` fields;
* ``require()``: raise :class:`~dipperdyn.errors.SweepError` ("stage X needs ...") if a
  module it needs is missing; called while the sweep file is validated, before any work;
* ``check(inputs, params)``: validate one point up front (raise ``SweepError``);
* ``group_key(point)`` and ``prepare(key)``: points with equal keys share the object
  ``prepare`` builds (a Shovel model, a factorised stiffness matrix). It is built at most once
  per worker process and key and kept in a small per-process LRU cache (:func:`prepared`);
* ``run(point, prepared, outdir) -> dict``: compute one point, write its files (CSV, VTU,
  PNG) into ``outdir`` and return its scalar results (float/int/str/bool), SI units.

The registry :data:`STAGES` is public: ``register(MyStage())`` adds a stage. Workers look a
stage up by the object shipped with each task, so a custom stage's class must be importable on
the workers (define it in an installed module, not in ``__main__``).

Built-in stages: ``dig`` (:func:`dipperdyn.dig_cycle`), ``stress`` (:mod:`dipperdyn.stress`),
``cracks`` and ``life`` (:mod:`dipperdyn.fracture`) and ``selftest`` (a tiny stage that sleeps,
raises or kills its own worker on request; used by the tests and to check a cluster).
"""

from __future__ import annotations

import functools
import importlib
import os
import signal
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Hashable

from ..errors import SweepError

__all__ = [
    "Input", "Stage", "STAGES", "register", "get_stage", "prepared", "clear_cache",
    "DigStage", "StressStage", "CracksStage", "LifeStage", "SelftestStage", "TABLE_6_2_MATERIALS",
]

#: The default load model of the stages that compute loads (``dig_cycle(model=...)``).
DEFAULT_MODEL = "dipperdyn"

# Table 6.2 of the dissertation: materials of experiment series II (density kg/m³).
TABLE_6_2_MATERIALS = {
    "base": 1450.0, "coal": 1200.0, "soil": 1700.0, "copper-ore": 2000.0, "limestone": 2400.0,
    "oil-sands": 2600.0, "granite": 2700.0, "iron-ore": 4500.0,
}


@dataclass(frozen=True)
class Input:
    """A stage input: value type (float, int, str, bool), default, whether it must be given.

    ``quantity`` names a row of ``dipperdyn/data/plausible.toml``: every value given in a sweep
    file is then checked against that plausible range (a likely unit slip is an error).
    """

    kind: type
    default: Any = None
    required: bool = False
    doc: str = ""
    quantity: str | None = None
    id_at_default: bool = True
    """Whether the input enters the point id when it has its default value. ``False`` for an
    input added to a stage later whose default is what the stage computed before it existed:
    stores made before keep their point ids, and any other value still gets its own id."""


#: The ``model`` input of the stages that compute loads: ``"dipperdyn"`` (the corrected model)
#: or ``"dissertation"`` (its own stated assumptions, docs/divergences.md). Left out of the
#: point id at its default, so stores made before the input existed keep their ids.
MODEL_INPUT = Input(str, DEFAULT_MODEL, doc="load model: 'dipperdyn' or 'dissertation' (docs/divergences.md)",
                    id_at_default=False)


class Stage:
    """Base class of stage adapters (see the module docstring)."""

    name: str = ""
    inputs: dict[str, Input] = {}
    outputs: dict[str, str] = {}
    """Documented scalar outputs: ``{name: "unit, meaning"}``."""
    cache_size: int = 4
    """How many prepared objects a worker keeps (LRU)."""
    positive_outputs: frozenset[str] = frozenset()
    """Outputs that must be > 0 to be a result (e.g. ``days``); every float output must be
    finite. A point breaking either is recorded ``failed`` naming the output, never ``done``."""

    def require(self) -> None:
        """Raise SweepError if a module the stage needs is missing."""

    def check(self, inputs: dict[str, Any], params) -> None:
        """Validate one point's inputs up front; raise SweepError naming the input."""

    def group_key(self, point) -> Hashable | None:
        """Key of the shared work of ``point``; ``None``: nothing shared."""
        return None

    def prepare(self, key: Hashable) -> Any:
        """Build the shared object of a group (called once per worker and key)."""
        return None

    def run(self, point, prepared: Any, outdir: Path) -> dict[str, Any]:  # pragma: no cover
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"<stage {self.name}>"


STAGES: dict[str, Stage] = {}


def register(stage: Stage, replace: bool = False) -> Stage:
    """Add ``stage`` to :data:`STAGES` under ``stage.name``."""
    if not stage.name:
        raise ValueError("a stage needs a non-empty name")
    if stage.name in STAGES and not replace and STAGES[stage.name] is not stage:
        raise ValueError(f"stage '{stage.name}' is already registered")
    STAGES[stage.name] = stage
    return stage


def get_stage(name: str, where: str = "") -> Stage:
    """The registered stage ``name``; SweepError naming the known stages otherwise."""
    try:
        return STAGES[name]
    except KeyError:
        pre = f"{where}: " if where else ""
        raise SweepError(f"{pre}unknown stage '{name}' (known stages: {', '.join(sorted(STAGES))})") from None


# Per-process cache of prepared objects -----------------------------------------------------
_CACHE: OrderedDict[tuple[str, Hashable], Any] = OrderedDict()
_LOCK = threading.Lock()


def prepared(stage: Stage, point) -> tuple[Any, float]:
    """``(stage.prepare(key), seconds spent preparing)``; cached per process, 0 s on a hit."""
    key = stage.group_key(point)
    if key is None:
        return None, 0.0
    ck = (stage.name, key)
    with _LOCK:
        if ck in _CACHE:
            _CACHE.move_to_end(ck)
            return _CACHE[ck], 0.0
        t0 = time.perf_counter()
        obj = stage.prepare(key)
        dt = time.perf_counter() - t0
        _CACHE[ck] = obj
        n = sum(1 for k in _CACHE if k[0] == stage.name)
        while n > max(1, stage.cache_size):
            old = next(k for k in _CACHE if k[0] == stage.name)
            del _CACHE[old]
            n -= 1
        return obj, dt


def clear_cache() -> None:
    """Drop every prepared object of this process."""
    with _LOCK:
        _CACHE.clear()


def _positive(inputs: dict[str, Any], *names: str) -> None:
    for n in names:
        v = inputs.get(n)
        if v is not None and not v > 0:
            raise SweepError(f"input '{n}' must be > 0, got {v!r}")


def _import(module: str, attr: str | None, stage: str, what: str) -> Any:
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise SweepError(f"stage {stage} needs {what} ({module}), which is not available: {exc}") from None
    if attr is None:
        return mod
    if not hasattr(mod, attr):
        raise SweepError(f"stage {stage} needs {module}.{attr} ({what}), which this installation lacks")
    return getattr(mod, attr)


@functools.lru_cache(maxsize=1)
def _material_names() -> list[str]:
    """Known material names: the digging module's registry if it has one, else Table 6.2."""
    for modname in ("dipperdyn.materials", "dipperdyn.digging"):
        try:
            mod = importlib.import_module(modname)
        except ImportError:
            continue
        for attr in ("list_materials", "MATERIALS"):
            obj = getattr(mod, attr, None)
            if callable(obj):
                try:
                    return sorted(obj())
                except Exception:  # noqa: BLE001 - a registry we cannot read: fall back
                    continue
            if isinstance(obj, dict):
                return sorted(obj)
    return sorted(TABLE_6_2_MATERIALS)


def _check_material(inputs: dict[str, Any]) -> None:
    m = inputs.get("material")
    if m is None:
        return
    names = _material_names()
    if m not in names:
        raise SweepError(f"unknown material '{m}' (known: {', '.join(names)})")


def check_model(inputs: dict[str, Any]) -> None:
    """SweepError unless the input ``model`` names a load model of ``dig_cycle``."""
    from ..digging.loads import LOAD_MODELS

    m = inputs.get("model", DEFAULT_MODEL)
    if m not in LOAD_MODELS:
        raise SweepError(f"input 'model' must be one of {', '.join(LOAD_MODELS)}, got {m!r}")


# dig -----------------------------------------------------------------------------------------
def _dig_cycle_function(stage: str = "dig") -> Callable:
    import dipperdyn

    fn = getattr(dipperdyn, "dig_cycle", None)
    if fn is None:
        fn = _import("dipperdyn.dynamics", "dig_cycle", stage, "the dig-cycle simulation dipperdyn.dig_cycle")
    # dig_cycle imports these lazily; check now so a half-installed package fails up front
    _import("dipperdyn.digging", None, stage, "the digging-force models")
    _import("dipperdyn.materials", None, stage, "the material table")
    return fn


class DigStage(Stage):
    """One dig cycle (:func:`dipperdyn.dig_cycle`) per point; Shovel model shared per params.

    ``c0_rule`` says which Zelenin C0 the cycle uses: ``"fixed"`` the input ``c0`` (series I),
    ``"material"`` the material's own C0, ``"series2"`` ``c0`` scaled by the material's density
    over 1450 kg/m³ (:func:`dipperdyn.materials.series2_c0`, series II of section 6.3.2).
    Signed peaks: the value at the largest magnitude (as ``DigCycle.summary``).
    """

    name = "dig"
    inputs = {
        "material": Input(str, "base", doc="material name (dipperdyn.materials.list_materials())"),
        "c0": Input(float, 10.0, doc="Zelenin penetrometer blow count C0 [-]", quantity="c0"),
        "c0_rule": Input(str, "fixed", doc="'fixed', 'material' or 'series2'"),
        "dt": Input(float, 1e-3, doc="time step [s]", quantity="time_step"),
        "save_csv": Input(bool, True, doc="write points/<id>/dig_cycle.csv (about 1 s, 2 MB at dt = 1 ms)"),
        "model": MODEL_INPUT,
    }
    outputs = {
        "hoist_torque_peak": "N·m, hoist torque at its largest magnitude",
        "hoist_torque_peak_time": "s, when",
        "crowd_force_peak": "N, crowd force at its largest magnitude",
        "crowd_force_peak_time": "s, when",
        "payload_mass_final": "kg, payload mass at the end of the cycle",
        "payload_capped_any": "bool, the payload hit the rated-payload cap",
        "cutting_resistance_peak": "N, largest cutting resistance",
        "c0_used": "-, Zelenin C0 the cycle used",
        "hoist_torque_rms": "N·m, RMS hoist torque over the cycle",
        "crowd_force_rms": "N, RMS crowd force over the cycle",
        "duration": "s, cycle duration",
        "n_steps": "-, number of time samples",
    }
    positive_outputs = frozenset({"hoist_torque_rms", "duration", "n_steps"})

    def require(self) -> None:
        _dig_cycle_function()

    def check(self, inputs, params) -> None:
        _positive(inputs, "c0", "dt")
        if inputs["dt"] >= params.dig_time:
            raise SweepError(f"input 'dt' ({inputs['dt']} s) must be smaller than dig_time ({params.dig_time} s)")
        if inputs["c0_rule"] not in ("fixed", "material", "series2"):
            raise SweepError(f"input 'c0_rule' must be 'fixed', 'material' or 'series2', got {inputs['c0_rule']!r}")
        _check_material(inputs)
        check_model(inputs)

    def group_key(self, point):
        return point.params  # frozen dataclass: hashable, equal params share one Shovel

    def prepare(self, key):
        from ..model import Shovel

        return Shovel.from_params(key)

    @staticmethod
    def c0_of(inputs) -> float | None:
        rule = inputs["c0_rule"]
        if rule == "fixed":
            return inputs["c0"]
        if rule == "material":
            return None
        from .. import materials

        return materials.series2_c0(materials.load_material(inputs["material"]), c0_ref=inputs["c0"])

    def cycle(self, shovel, inputs):
        return _dig_cycle_function()(shovel, material=inputs["material"], c0=self.c0_of(inputs), dt=inputs["dt"],
                                     model=inputs.get("model", DEFAULT_MODEL))

    def run(self, point, prepared, outdir: Path) -> dict[str, Any]:
        import numpy as np

        cyc = self.cycle(prepared, point.inputs)
        if point.inputs["save_csv"]:
            cyc.to_csv(outdir / "dig_cycle.csv")
        t = np.asarray(cyc.t, float)
        tau = np.asarray(cyc.hoist_torque, float)
        f = np.asarray(cyc.crowd_force, float)
        if hasattr(cyc, "summary"):
            out = dict(cyc.summary())
        else:  # the documented minimum of the DigCycle interface
            ih, ic = int(np.argmax(np.abs(tau))), int(np.argmax(np.abs(f)))
            out = {"hoist_torque_peak": float(tau[ih]), "hoist_torque_peak_time": float(t[ih]),
                   "crowd_force_peak": float(f[ic]), "crowd_force_peak_time": float(t[ic]),
                   "payload_mass_final": float(np.asarray(cyc.payload_mass, float)[-1])}
        out.update({
            "c0_used": float(getattr(cyc, "c0", np.nan)),
            "hoist_torque_rms": float(np.sqrt(np.mean(tau**2))),
            "crowd_force_rms": float(np.sqrt(np.mean(f**2))),
            "duration": float(t[-1] - t[0]),
            "n_steps": int(t.size),
        })
        return out


# stress --------------------------------------------------------------------------------------
class StressStage(Stage):
    """Dipper stress history of one dig cycle (:func:`dipperdyn.stress.dig_stress`).

    ``prepare`` meshes the dipper of the point's params and assembles, factorises and solves
    the unit load cases once (:class:`dipperdyn.stress.dig_stress.DipperStressModel`): every
    point with the same params and mesh settings (all materials, C0, ...) reuses it on that
    worker, and a point then costs one superposition. The dig cycle is computed as in the dig
    stage (same ``material``, ``c0``, ``c0_rule``, ``dt``).
    """

    name = "stress"
    inputs = {
        "material": Input(str, "base", doc="material name"),
        "c0": Input(float, 10.0, doc="Zelenin C0 [-]", quantity="c0"),
        "c0_rule": Input(str, "fixed", doc="'fixed', 'material' or 'series2' (see the dig stage)"),
        "dt": Input(float, 0.01, doc="dig time step [s]", quantity="time_step"),
        "steps": Input(int, 61, doc="evenly spaced steps of the cycle evaluated; 0: every step"),
        "mesh_size": Input(float, 0.12, doc="in-plane element size [m]", quantity="mesh_size"),
        "mesh_kernel": Input(str, "occ", doc="gmsh kernel 'occ' or 'geo' (same mesh, faster)"),
        "half": Input(bool, False, doc="half model on the symmetry plane"),
        "order": Input(int, 2, doc="finite-element order (1 or 2)"),
        "plots": Input(bool, True, doc="write the PNG contour and history plots"),
        "model": MODEL_INPUT,
    }
    outputs = {
        "max_von_mises": "Pa, largest von Mises stress in the dipper over the cycle",
        "time_of_max": "s, when",
        "yield_ratio": "-, max_von_mises / yield strength",
        "max_von_mises_<component>": "Pa, per component (side walls, bottom, back, teeth, ...)",
    }

    def _api(self):
        import importlib.util

        for dep in ("sfepy", "gmsh", "meshio"):
            if importlib.util.find_spec(dep) is None:
                raise SweepError(f"stage stress needs {dep}; install it with: pip install 'dipperdyn[stress]'")
        mods = {}
        for sub, attrs in (("dig_stress", ("dig_stress", "DipperStressModel", "Steel")),
                           ("geometry", ("load_dipper_geometry",)), ("mesh", ("mesh_dipper",))):
            mod = _import(f"dipperdyn.stress.{sub}", None, "stress", "the dipper stress model")
            for a in attrs:
                if not hasattr(mod, a):
                    raise SweepError(f"stage stress needs dipperdyn.stress.{sub}.{a}, which this installation lacks")
            mods[sub] = mod
        return mods

    def require(self) -> None:
        self._api()
        _dig_cycle_function("stress")

    def check(self, inputs, params) -> None:
        DigStage.check(self, inputs, params)  # material, c0, c0_rule, dt
        _positive(inputs, "mesh_size")
        if inputs["steps"] < 0:
            raise SweepError(f"input 'steps' must be >= 0, got {inputs['steps']!r}")
        if inputs["order"] not in (1, 2):
            raise SweepError(f"input 'order' must be 1 or 2, got {inputs['order']!r}")
        if inputs["mesh_kernel"] not in ("occ", "geo"):
            raise SweepError(f"input 'mesh_kernel' must be 'occ' or 'geo', got {inputs['mesh_kernel']!r}")

    def group_key(self, point):
        i = point.inputs
        return (point.params, i["mesh_size"], i["mesh_kernel"], i["half"], i["order"])

    def prepare(self, key):
        from ..model import Shovel

        params, mesh_size, kernel, half, order = key
        api = self._api()
        g = api["geometry"].load_dipper_geometry(params=params)
        mesh = api["mesh"].mesh_dipper(g, size=mesh_size, half=half, kernel=kernel)
        # as dig_stress(match_dipper_mass=True): FE self-weight = the dynamics' dipper weight
        model = api["dig_stress"].DipperStressModel(
            mesh, api["dig_stress"].Steel(), order=order, body_density=params.dipper_mass / g.volume)
        return Shovel.from_params(params), model

    def run(self, point, prepared, outdir: Path) -> dict[str, Any]:
        shovel, model = prepared
        inp = point.inputs
        cyc = DigStage.cycle(DigStage(), shovel, inp)
        res = self._api()["dig_stress"].dig_stress(cyc, model=model, steps=inp["steps"] or None)
        res.write(outdir, plots=inp["plots"])
        vm, t = res.peak("dipper")
        out: dict[str, Any] = {"max_von_mises": vm, "time_of_max": t, "yield_ratio": vm / res.yield_strength}
        for j, c in enumerate(res.components):
            if c != "dipper":
                out[f"max_von_mises_{c}"] = float(res.max_von_mises[:, j].max())
        return out


# cracks and life -----------------------------------------------------------------------------
@functools.lru_cache(maxsize=1)
def _crack_names() -> list[str]:
    return list(importlib.import_module("dipperdyn.fracture").list_cracks())


class CracksStage(Stage):
    """Stress intensity factor of one crack: :func:`dipperdyn.fracture.sif`.

    ``crack`` is a preset (``dipperdyn.fracture.list_cracks()``: I-IX of Table 6.3, rep-*),
    ``crack_size`` the half surface length c [m], depth ``aspect * c`` (Diss. 6.4: a = c/2).
    """

    name = "cracks"
    inputs = {
        "crack": Input(str, required=True, doc="crack preset (location and orientation)"),
        "crack_size": Input(float, required=True, doc="crack length c [m] (half surface length)",
                            quantity="crack_length"),
        "aspect": Input(float, 0.5, doc="depth / length a/c", quantity="crack_aspect"),
    }
    outputs = {
        "k_max": "Pa·m^0.5, larger of the two below",
        "k_deepest": "Pa·m^0.5, SIF range at the deepest point",
        "k_surface": "Pa·m^0.5, SIF range at the surface point",
    }
    positive_outputs = frozenset({"k_max"})
    _func = "sif"

    def _api(self):
        mod = _import("dipperdyn.fracture", None, self.name, "the crack model")
        for attr in (self._func, "list_cracks"):
            if not hasattr(mod, attr):
                raise SweepError(f"stage {self.name} needs dipperdyn.fracture.{attr}, which this installation lacks")
        return mod

    def require(self) -> None:
        self._api()

    def check(self, inputs, params) -> None:
        _positive(inputs, "crack_size", "aspect", "a_critical")
        names = _crack_names()
        if inputs["crack"] not in names:
            raise SweepError(f"unknown crack '{inputs['crack']}' (known: {', '.join(names)})")

    def _kwargs(self, inputs) -> dict[str, Any]:
        return {"aspect": inputs["aspect"]}

    def run(self, point, prepared, outdir: Path) -> dict[str, Any]:
        inp = point.inputs
        res = getattr(self._api(), self._func)(point.params, inp["crack"], inp["crack_size"], **self._kwargs(inp))
        if isinstance(res, (int, float)):
            return {next(iter(self.outputs)): float(res)}
        out = {k: float(getattr(res, k)) for k in self.outputs if hasattr(res, k)}
        if not out:
            raise SweepError(f"dipperdyn.fracture.{self._func} returned {type(res).__name__} without {list(self.outputs)}")
        return out


class LifeStage(CracksStage):
    """Remaining fatigue life of one crack (Paris law): :func:`dipperdyn.fracture.remaining_life`."""

    name = "life"
    inputs = {
        "crack": Input(str, required=True, doc="crack preset (location and orientation)"),
        "crack_size": Input(float, required=True, doc="initial crack length c [m]", quantity="crack_length"),
        "a_critical": Input(float, 0.1, doc="critical crack length [m] (Diss. 7.3.3: 100 mm)",
                            quantity="crack_length"),
        "sif_source": Input(str, "newman-raju", doc="SIF source of dipperdyn.fracture (newman-raju, seed)"),
    }
    outputs = {
        "cycles": "-, load cycles from crack_size to a_critical",
        "days": "d, remaining life at the dissertation's cycles per day",
    }
    positive_outputs = frozenset({"cycles", "days"})
    _func = "remaining_life"

    def _kwargs(self, inputs) -> dict[str, Any]:
        return {"a_critical": inputs["a_critical"], "sif_source": inputs["sif_source"]}


# selftest ------------------------------------------------------------------------------------
class SelftestStage(Stage):
    """A tiny stage for tests and cluster checks: ``y = x²`` after ``sleep`` seconds.

    ``fail = true`` raises; ``kill = "always"`` kills the worker process mid-point;
    ``kill = "once:DIR"`` does so only the first time (a marker file in DIR remembers), so the
    retried point succeeds. ``group`` points share one prepared object (counts in
    :attr:`prepare_count`, per process).
    """

    name = "selftest"
    inputs = {
        "x": Input(float, required=True),
        "sleep": Input(float, 0.0, doc="seconds to sleep"),
        "fail": Input(bool, False, doc="raise an error"),
        "kill": Input(str, "no", doc="'no', 'always' or 'once:DIR'"),
        "group": Input(int, 0, doc="group key"),
    }
    outputs = {"y": "x squared"}
    prepare_count = 0

    def check(self, inputs, params) -> None:
        k = inputs["kill"]
        if not (k in ("no", "always") or k.startswith("once:")):
            raise SweepError(f"input 'kill' must be 'no', 'always' or 'once:DIR', got {k!r}")
        if inputs["sleep"] < 0:
            raise SweepError(f"input 'sleep' must be >= 0, got {inputs['sleep']!r}")

    def group_key(self, point):
        return point.inputs["group"]

    def prepare(self, key):
        type(self).prepare_count += 1
        return {"group": key}

    def run(self, point, prepared, outdir: Path) -> dict[str, Any]:
        inp = point.inputs
        time.sleep(inp["sleep"] / 2)
        kill = inp["kill"]
        if kill == "always" or kill.startswith("once:"):
            marker = None
            if kill.startswith("once:"):
                marker = Path(kill[5:]) / f"killed-{point.id}"
            if marker is None or not marker.exists():
                if marker is not None:
                    marker.parent.mkdir(parents=True, exist_ok=True)
                    marker.write_text(str(os.getpid()))
                os.kill(os.getpid(), signal.SIGKILL)
        time.sleep(inp["sleep"] / 2)
        if inp["fail"]:
            raise ValueError(f"selftest failure requested at x={inp['x']}")
        (outdir / "selftest.txt").write_text(f"x={inp['x']!r}\n")
        return {"y": inp["x"] ** 2, "group_seen": prepared["group"]}


for _s in (DigStage(), StressStage(), CracksStage(), LifeStage(), SelftestStage()):
    register(_s)
