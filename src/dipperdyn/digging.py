"""Digging loads on the dipper (dissertation sections 2.2, 3.2, 5.1.3-5.1.5, 5.3.4).

Hemami's six forces (section 2.2) as dipperdyn computes them:

* f3 + f4, the cutting resistance ``F_r``: Zelenin et al. (1985) (2.7), or McKyes' universal
  earthmoving equation (2.3) as a second model. It acts at the tip along the trajectory tangent,
  opposing the motion, and is resolved into ``F_t`` (tip-frame x4, along the dipper bottom) and
  ``F_n`` (tip-frame y4) as in section 5.1.5.
* f1, the payload: swept area (5.4) x dipper width x density x g, never decreasing, capped at
  the rated payload, applied at the centroid (5.6) of the payload polygon in the dipper.
* f5, payload inertia ``-m a_centroid`` (off by default, section 3.2); f2 (zero by default).
* f6 = m3 g, the dipper self-weight, reported only (gravity on the link in the dynamics).
* the side-wall thrust of the payload from the at-rest earth pressure (5.10)-(5.11).

Every force model is a small pure function on NumPy arrays in SI units;
:func:`digging_loads` strings them together along a trajectory. The modelling choices (depth of
cut, filling rule, payload cap) are explained in ``docs/digging.md``.

Frames: frame 0 at the saddle pivot, x to the bank, y up. The tip frame (D-H frame 4) sits at the
lip with orientation ``phi = theta1 + beta``: ``x4 = (cos phi, sin phi)`` along the dipper bottom
out through the lip, ``y4 = (-sin phi, cos phi)`` towards the interior. The dipper's inner profile
is the rectangle ``x4 in [-dipper_inner_length, 0]``, ``y4 in [0, dipper_inner_height]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import kinematics, trajectory
from .errors import MaterialError, ParameterError, TrajectoryError
from .materials import Material, load_material
from .params import ShovelParams

__all__ = [
    "DiggingLoads",
    "digging_loads",
    "CUTTING_MODELS",
    "ZELENIN_Z",
    "zelenin_resistance",
    "zelenin_z",
    "mckyes_factors",
    "mckyes_resistance",
    "cutting_angle",
    "depth_of_cut",
    "swept_area",
    "fill_polygon",
    "polygon_moments",
    "polygon_centroid",
    "side_wall_thrust",
    "payload_acceleration",
]

#: Zelenin's teeth coefficient used by the dissertation (Table 5.2: z = 1.2, the a = b entry of
#: Table 2.2); Table 2.1 has no row for a 4.6 m wide dipper.
ZELENIN_Z = 1.2
#: Names accepted by ``digging_loads(cutting_model=...)``.
CUTTING_MODELS = ("zelenin", "mckyes")

# McKyes' rake angle is clipped to this range [rad]: cot(alpha) diverges at 0, and the planar
# wedge of McKyes (1985) is derived for blades no steeper than vertical.
_RAKE_MIN = math.radians(5.0)
_RAKE_MAX = math.radians(90.0)


# --------------------------------------------------------------------------------------------
# Cutting resistance models
# --------------------------------------------------------------------------------------------
def zelenin_resistance(
    depth: ArrayLike, width: ArrayLike, cutting_angle: ArrayLike, c0: float, z: float = ZELENIN_Z
) -> NDArray[np.float64]:
    """Zelenin et al. (1985) cutting resistance of a toothed bucket, dissertation (2.7).

    In Zelenin's own units::

        P [N] = 10 C0 d^1.35 (1 + 2.6 w)(1 + 0.0075 beta') z

    with d the depth of cut in **cm**, w the cutting-edge length (bucket width) in **m**, beta'
    the cutting angle in **degrees** and C0 the number of blows of the DorNII dynamic densimeter
    (2.5 kg drop on a 1 cm² rod, blows per 10 cm). The factor 10 turns the original kgf into N.
    (Evidence: Table 2.1 gives d in cm and w in m; 6.3.1 defines C0 by the cm-based test.) This
    function takes and returns SI: ``depth`` [m], ``width`` [m], ``cutting_angle`` [rad], result
    [N]; the conversion happens here and nowhere else.

    >>> round(float(zelenin_resistance(0.1217, 4.6241, 0.0, c0=10.0)) / 1e3, 1)  # 5.2.2 hand check
    45.6
    """
    d_cm = 100.0 * np.maximum(np.asarray(depth, float), 0.0)
    w = np.asarray(width, float)
    beta_deg = np.degrees(np.asarray(cutting_angle, float))
    return 10.0 * c0 * d_cm**1.35 * (1.0 + 2.6 * w) * (1.0 + 0.0075 * beta_deg) * z


# Table 2.1: rows of w [m] with z at d = 50 cm (low) and d = 25 cm (high).
_Z_TABLE_W = ((0.25, 0.50, 0.55, 0.75), (0.50, 0.75, 0.63, 0.78), (0.75, 1.00, 0.69, 0.80), (1.00, 1.25, 0.71, 0.82))
# Table 2.2: multiplier of z against the tooth spacing ratio a/b ("a = 2b-3b" -> 2 and 3).
_Z_RATIO = ((1.0, 1.2), (2.0, 1.0), (3.0, 1.0), (4.0, 1.1), (5.0, 1.25))


def zelenin_z(depth: float, width: float, spacing_ratio: float = 1.0) -> float:
    """Zelenin's teeth coefficient z from Tables 2.1 and 2.2 (dissertation section 2.2).

    Table 2.1 gives, per range of w, the z range for d from 50 cm (lower value) to 25 cm (upper
    value; "z increases as d decreases"); z is interpolated linearly in d and clamped outside
    25-50 cm. Widths outside 0.25-1.25 m use the nearest row (extrapolation: the table was
    measured on small buckets). Table 2.2 multiplies by a factor of the tooth spacing ratio a/b
    (1.2 at a = b, 1 at 2-3, 1.1 at 4, 1.25 at 5), interpolated and clamped.

    Args:
        depth: [m] depth of cut. width: [m] cutting width. spacing_ratio: a/b [-].

    >>> zelenin_z(0.25, 0.3, 2.0), zelenin_z(0.50, 2.0, 1.0)
    (0.75, 0.852)
    """
    if not (depth >= 0 and width > 0 and spacing_ratio > 0):
        raise ParameterError(
            f"zelenin_z: need depth >= 0, width > 0, spacing_ratio > 0; got {depth!r}, {width!r}, {spacing_ratio!r}"
        )
    row = next((r for r in _Z_TABLE_W if width <= r[1]), _Z_TABLE_W[-1])
    lo, hi = row[2], row[3]
    d_cm = min(max(100.0 * depth, 25.0), 50.0)
    z = hi + (lo - hi) * (d_cm - 25.0) / 25.0
    rs, fs = zip(*_Z_RATIO)
    return round(z * float(np.interp(spacing_ratio, rs, fs)), 12)


def mckyes_factors(rake_angle: ArrayLike, phi: float, delta: float) -> dict[str, NDArray[np.float64]]:
    """N-factors of McKyes' (1985) planar-wedge universal earthmoving equation (2.3).

    For a blade at rake angle alpha (from the cutting direction), soil friction phi and soil-tool
    friction delta, with the rupture plane at beta from the cutting direction and
    ``D = cos(alpha + delta) + sin(alpha + delta) cot(beta + phi)``::

        N_gamma = (cot alpha + cot beta) / (2 D)        N_q  = 2 N_gamma
        N_c  = (1 + cot beta cot(beta + phi)) / D       N_ca = (1 - cot alpha cot(beta + phi)) / D
        N_a  = (tan beta + cot(beta + phi)) / (D (1 + tan beta cot alpha))

    beta is the rupture angle that minimises N_gamma (searched on a 0.1° grid).
    For a vertical, smooth blade N_gamma = K_p / 2 (Rankine passive), which the tests check.

    Returns:
        dict with ``N_gamma, N_c, N_q, N_ca, N_a, beta`` (arrays shaped like ``rake_angle``).
    """
    a = np.clip(np.asarray(rake_angle, float), _RAKE_MIN, _RAKE_MAX)
    b = np.radians(np.arange(0.5, 90.0, 0.1))
    cotbp_grid = 1.0 / np.tan(b + phi)
    flat = a.reshape(-1)
    beta = np.empty_like(flat)
    chunk = max(1, 2**20 // b.size)  # bound the (angles x grid) work arrays to ~8 MB each
    for i0 in range(0, flat.size, chunk):
        ac = flat[i0:i0 + chunk, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            D = np.cos(ac + delta) + np.sin(ac + delta) * cotbp_grid
            ng = np.where(D > 1e-9, 0.5 * (1.0 / np.tan(ac) + 1.0 / np.tan(b)) / D, np.inf)
        beta[i0:i0 + chunk] = b[np.argmin(ng, axis=-1)]
    beta = beta.reshape(a.shape)
    D = np.cos(a + delta) + np.sin(a + delta) / np.tan(beta + phi)
    cota, cotb, cotbp = 1.0 / np.tan(a), 1.0 / np.tan(beta), 1.0 / np.tan(beta + phi)
    n_gamma = 0.5 * (cota + cotb) / D
    return {
        "N_gamma": n_gamma,
        "N_c": (1.0 + cotb * cotbp) / D,
        "N_q": 2.0 * n_gamma,
        "N_ca": (1.0 - cota * cotbp) / D,
        "N_a": (np.tan(beta) + cotbp) / (D * (1.0 + np.tan(beta) * cota)),
        "beta": beta,
    }


def mckyes_resistance(
    depth: ArrayLike,
    width: float,
    rake_angle: ArrayLike,
    material: Material,
    speed: ArrayLike = 0.0,
    surcharge: float = 0.0,
    gravity: float = 9.81,
) -> NDArray[np.float64]:
    """Cutting resistance along the direction of motion by McKyes' UEE (2.3), SI in and out.

    ``P = (gamma g d² N_gamma + c d N_c + C_a d N_ca + q d N_q + gamma v² d N_a) w`` is the soil
    reaction on the blade, inclined at delta to the blade normal; its component along the motion
    (the draft) is ``H = P sin(alpha + delta) + C_a d w cot(alpha)`` (McKyes 1985), returned [N].
    gamma is the density [kg/m³], so ``gamma g`` is the unit weight; d [m]; w [m]; v [m/s];
    q [Pa]; alpha [rad], clipped to [5°, 90°] (see ``docs/digging.md``).
    """
    d = np.maximum(np.asarray(depth, float), 0.0)
    v = np.asarray(speed, float)
    N = mckyes_factors(rake_angle, material.friction_angle, material.wall_friction_angle)
    a = np.clip(np.asarray(rake_angle, float), _RAKE_MIN, _RAKE_MAX)
    rho, c, ca = material.density, material.cohesion, material.adhesion
    P = (
        rho * gravity * d**2 * N["N_gamma"] + c * d * N["N_c"] + ca * d * N["N_ca"]
        + surcharge * d * N["N_q"] + rho * v**2 * d * N["N_a"]
    ) * width
    return P * np.sin(a + material.wall_friction_angle) + ca * d * width / np.tan(a)


def cutting_angle(tangent_angle: ArrayLike, orientation: ArrayLike) -> NDArray[np.float64]:
    """Cutting angle beta' [rad]: direction of motion measured from the dipper bottom x4.

    ``beta' = atan2(t . y4, t . x4)`` with t the unit tangent of the trajectory: 0 when the dipper
    slides along its bottom (teeth first), 90° when it moves towards its interior. Folded into
    [0, pi] (motion towards -y4, bottom plate leading, is mirrored: the teeth see the same angle).
    """
    ang = np.asarray(tangent_angle, float) - np.asarray(orientation, float)
    ang = (ang + np.pi) % (2 * np.pi) - np.pi
    return np.abs(ang)


# --------------------------------------------------------------------------------------------
# Geometry of the cut: depth of cut and swept area
# --------------------------------------------------------------------------------------------
def _unit_tangent(traj: trajectory.Trajectory) -> NDArray[np.float64]:
    """Unit tangent of the motion (n, 2); from the path geometry where the speed vanishes; 0 if none."""
    v = np.stack([traj.xd, traj.yd], axis=-1)
    s = np.hypot(v[:, 0], v[:, 1])
    scale = max(float(np.max(s)), 1e-300)
    small = s <= 1e-9 * scale
    if np.any(small):
        g = np.stack([np.gradient(traj.x, traj.t), np.gradient(traj.y, traj.t)], axis=-1)
        v = np.where(small[:, None], g, v)
        s = np.hypot(v[:, 0], v[:, 1])
    out = np.zeros_like(v)
    ok = s > 0
    out[ok] = v[ok] / s[ok, None]
    return out


def _frontier(x: NDArray[np.float64]) -> NDArray[np.bool_]:
    """True where the tip is at (or beyond) the furthest x reached so far: it cuts intact bank."""
    xmax = np.maximum.accumulate(x)
    return x >= xmax - 1e-9 * (1.0 + np.abs(xmax))


def depth_of_cut(traj: trajectory.Trajectory, tangent: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """Depth of cut d [m]: thickness of the slice being cut, normal to the trajectory at the tip.

    The dissertation's (5.3) ``d = O4(y) - O4(x)`` is garbled (it subtracts a length along x from
    one along y). dipperdyn measures the slice the dipper is taking: from the tip, along the
    normal of the trajectory that points to the free side of the cut (the left of the direction
    of motion for a dig towards the bank and upwards), to the intact bench surface (the face,
    capped at the crest by :meth:`trajectory.Bench.surface_height`). ``d = 0`` where the tip is
    outside the bank, where the ray never leaves the bank, and where the tip moves inside
    material it has already removed (x below the furthest x reached, e.g. (5.2) after
    t ≈ 2.517 s, when x(t) decreases and the tip runs back down its own cut).

    The surface is piecewise linear (floor left of the toe, face, top right of the crest), so the
    first exit of the ray is found in closed form: for each segment, the ray parameter
    ``s = -g0 / g'`` where ``g`` (height of the ray point above the surface line) crosses zero
    upwards, kept when it lies on the segment; the smallest positive one wins.

    ``tangent`` (n, 2) is the unit tangent of the motion if already computed (else derived).
    """
    bench = traj.bench
    tan_ = _unit_tangent(traj) if tangent is None else tangent
    nx, ny = -tan_[:, 1], tan_[:, 0]  # left normal
    px, py = traj.x, traj.y
    ta = math.tan(bench.face_angle)
    x_crest = bench.crest_x
    y_top = bench.toe_y + bench.height
    g0 = py - (bench.toe_y + bench.surface_height(px))
    inside = g0 < 0
    big = np.inf
    with np.errstate(divide="ignore", invalid="ignore"):
        # face: g = (y - toe_y) - (x - toe_x) tan(alpha), for toe_x <= x <= crest_x
        gf0 = (py - bench.toe_y) - (px - bench.toe_x) * ta
        gfd = ny - nx * ta
        sf = np.where(gfd > 0, -gf0 / gfd, big)
        xf = px + sf * nx
        sf = np.where((xf >= bench.toe_x - 1e-12) & (xf <= x_crest + 1e-12) & (sf >= 0), sf, big)
        # top: g = y - y_top for x >= crest_x; floor: g = y - toe_y for x <= toe_x
        st = np.where(ny > 0, (y_top - py) / ny, big)
        st = np.where((px + st * nx >= x_crest - 1e-12) & (st >= 0), st, big)
        sb = np.where(ny > 0, (bench.toe_y - py) / ny, big)
        sb = np.where((px + sb * nx <= bench.toe_x + 1e-12) & (sb >= 0), sb, big)
    d = np.minimum(np.minimum(sf, st), sb)
    has = np.isfinite(d)
    moving = np.hypot(tan_[:, 0], tan_[:, 1]) > 0
    return np.where(inside & has & moving & _frontier(px), np.where(has, d, 0.0), 0.0)


def swept_area(traj: trajectory.Trajectory) -> NDArray[np.float64]:
    """Swept area A_c [m²] of (5.4): bench material between the surface and the trajectory.

    ``A(t) = ∫_{x0}^{X(t)} [S(x) - h(x)]⁺ dx`` with S the intact surface height above the toe
    (:meth:`trajectory.Bench.surface_height`, so the face is capped at the crest, where (5.4)'s
    triangle ``½ (x_t - x0)² tan α`` is not), h the tip height above the toe along the advancing
    part of the path, x0 the first trajectory point (the tip's first contact, the toe for the
    default dig) and X(t) the furthest x reached so far. Integrated by the trapezoidal rule on the
    trajectory samples. A(t) never decreases: when (5.2)'s x(t) turns back (t ≈ 2.517 s) the
    material already cut stays in the dipper.
    """
    bench = traj.bench
    x = traj.x
    f = np.maximum(bench.surface_height(x) - (traj.y - bench.toe_y), 0.0)
    front = _frontier(x)
    idx = np.maximum.accumulate(np.where(front, np.arange(x.size), 0))
    xe, fe = x[idx], f[idx]
    dA = np.zeros_like(x)
    dA[1:] = 0.5 * (fe[1:] + fe[:-1]) * np.maximum(xe[1:] - xe[:-1], 0.0)
    return np.maximum.accumulate(np.cumsum(dA))


# --------------------------------------------------------------------------------------------
# Payload polygon, centroid and side-wall thrust
# --------------------------------------------------------------------------------------------
def fill_rectangle(area: ArrayLike, length: float, height: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Payload rectangle ``[-length, front] x [0, top]`` in the tip frame [m] for an in-dipper area [m²].

    Filling rule: the material is heaped against the back plate (x4 = -length) over the full
    inner height and its front advances towards the lip as the dipper fills — the crowd pushes
    the dipper into the bank and the cut slice is forced to the back (Hemami 1994's picture of a
    filling bucket; the dissertation's remark, 5.1.4, that payload and dipper centroids start apart
    and approach each other as the dipper fills). Once the struck profile (area length x height)
    is full, further material heaps over the whole length above the struck level (y4 > height):
    ``front = -length + A / height, top = height`` for ``A <= length height``, else
    ``front = 0, top = A / length``.

    Returns:
        ``(front, top)`` [m], each shaped like ``area``.
    """
    A = np.maximum(np.asarray(area, float), 0.0)
    partial = A <= length * height
    front = np.where(partial, -length + A / height, 0.0)
    top = np.where(partial, height, A / length)
    return front, top


def fill_polygon(area: ArrayLike, length: float, height: float) -> NDArray[np.float64]:
    """Payload polygon in the tip frame (..., 4, 2) [m] for an in-dipper area [m²].

    The rectangle of :func:`fill_rectangle`; vertices counter-clockwise: back-bottom,
    front-bottom, front-top, back-top.
    """
    return _rectangle_vertices(*fill_rectangle(area, length, height), length)


def _rectangle_vertices(front: NDArray[np.float64], top: NDArray[np.float64], length: float) -> NDArray[np.float64]:
    """Vertices (..., 4, 2) of ``[-length, front] x [0, top]``, counter-clockwise from back-bottom."""
    back = np.full_like(front, -length)
    zero = np.zeros_like(front)
    xs = np.stack([back, front, front, back], axis=-1)
    ys = np.stack([zero, zero, top, top], axis=-1)
    return np.stack([xs, ys], axis=-1)


def rectangle_moments(x0: ArrayLike, x1: ArrayLike, y0: ArrayLike, y1: ArrayLike) -> dict[str, NDArray[np.float64]]:
    """Area and moments of axis-aligned rectangles ``[x0, x1] x [y0, y1]`` (closed form).

    ``A = (x1 - x0)(y1 - y0)``, ``Sx = A (x0 + x1) / 2``, ``Sy = A (y0 + y1) / 2``,
    ``Ixx = (x1³ - x0³)(y1 - y0) / 3``, ``Iyy = (x1 - x0)(y1³ - y0³) / 3``,
    ``Ixy = (x1² - x0²)(y1² - y0²) / 4``; same keys and sign convention as
    :func:`polygon_moments` (positive for x1 >= x0, y1 >= y0).
    """
    x0, x1, y0, y1 = (np.asarray(z, float) for z in (x0, x1, y0, y1))
    dx, dy = x1 - x0, y1 - y0
    A = dx * dy
    return {
        "A": A,
        "Sx": 0.5 * A * (x0 + x1),
        "Sy": 0.5 * A * (y0 + y1),
        "Ixx": (x1**3 - x0**3) * dy / 3.0,
        "Iyy": dx * (y1**3 - y0**3) / 3.0,
        "Ixy": 0.25 * (x1 * x1 - x0 * x0) * (y1 * y1 - y0 * y0),
    }


def polygon_moments(vertices: ArrayLike, second: bool = True) -> dict[str, NDArray[np.float64]]:
    """Area and first/second moments of simple polygons (..., m, 2) by Green's theorem.

    Returns ``A = ∬dA``, ``Sx = ∬x dA``, ``Sy = ∬y dA`` and, if ``second``, ``Ixx = ∬x² dA``,
    ``Iyy = ∬y² dA``, ``Ixy = ∬xy dA`` (signed: positive for counter-clockwise vertices). With
    edges (x0, y0) -> (x1, y1) and ``cr = x0 y1 - x1 y0``:
    ``A = Σ cr / 2``, ``Sx = Σ (x0 + x1) cr / 6``, ``Ixx = Σ (x0² + x0 x1 + x1²) cr / 12``,
    ``Ixy = Σ (x0 y1 + 2 x0 y0 + 2 x1 y1 + x1 y0) cr / 24``.
    """
    P = np.asarray(vertices, float)
    m = P.shape[-2]
    # vertex axis first and contiguous: the sums below then add whole rows (fast) instead of
    # reducing a short strided last axis
    x0 = np.ascontiguousarray(np.moveaxis(P[..., 0], -1, 0))
    y0 = np.ascontiguousarray(np.moveaxis(P[..., 1], -1, 0))
    nxt = np.r_[1:m, 0]
    x1, y1 = x0[nxt], y0[nxt]
    cr = x0 * y1 - x1 * y0
    out = {
        "A": 0.5 * cr.sum(0),
        "Sx": ((x0 + x1) * cr).sum(0) / 6.0,
        "Sy": ((y0 + y1) * cr).sum(0) / 6.0,
    }
    if second:
        out["Ixx"] = ((x0 * x0 + x0 * x1 + x1 * x1) * cr).sum(0) / 12.0
        out["Iyy"] = ((y0 * y0 + y0 * y1 + y1 * y1) * cr).sum(0) / 12.0
        out["Ixy"] = ((x0 * (y1 + 2 * y0) + x1 * (2 * y1 + y0)) * cr).sum(0) / 24.0
    return out


def polygon_centroid(vertices: ArrayLike, moments: dict[str, NDArray[np.float64]] | None = None) -> NDArray[np.float64]:
    """Centroid (5.6) ``(∬x dA, ∬y dA) / ∬dA`` of polygons (..., m, 2) -> (..., 2) [m].

    A polygon of zero area returns the mean of its vertices. ``moments`` may pass the
    polygons' :func:`polygon_moments` if already computed.
    """
    P = np.asarray(vertices, float)
    M = polygon_moments(P, second=False) if moments is None else moments
    A = M["A"]
    ok = np.abs(A) > 1e-300
    safe = np.where(ok, A, 1.0)
    c = np.stack([M["Sx"] / safe, M["Sy"] / safe], axis=-1)
    if not np.all(ok):
        c[~ok] = P[~ok].mean(axis=-2)
    return c


def _rot(phi: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotate tip-frame vectors v (..., 2) into frame 0 by the orientation phi (...)."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def side_wall_thrust(
    wall_polygon: ArrayLike, top_height: ArrayLike, orientation: ArrayLike, density: float,
    friction_angle: float, gravity: float = 9.81, moments: dict[str, NDArray[np.float64]] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """At-rest earth-pressure thrust of the payload on one side wall, (5.10)-(5.11).

    At a point of the wetted wall at depth ``z = top - y`` (world vertical, below the highest
    point of the payload) the vertical pressure is the overburden ``P_v = rho g z`` and the
    horizontal (wall-normal) pressure ``P_h = k P_v`` with ``k = 1 - sin(phi)`` (Jaky). The side
    wall is parallel to the plane of motion, so the wetted area is the payload polygon (tip frame)
    and the resultant per wall is ``F = k rho g ∬ z dA`` acting at the centre of pressure
    ``∬ r z dA / ∬ z dA``.

    Args:
        wall_polygon: (..., m, 2) wetted wall region, tip frame [m], counter-clockwise.
        top_height: (...) [m] world height of the payload top *relative to the tip*.
        orientation: (...) [rad] dipper orientation theta1 + beta.
        moments: the wall polygons' :func:`polygon_moments` (with second moments), if known.

    Returns:
        ``(force [N] (...), point (..., 2) tip frame [m])``; zero area gives force 0 and the
        polygon's centroid as the point.
    """
    M = polygon_moments(wall_polygon) if moments is None else moments
    phi = np.asarray(orientation, float)
    s, c = np.sin(phi), np.cos(phi)
    a0 = np.asarray(top_height, float)
    # depth z = a0 - (s x4 + c y4), linear in the tip-frame coordinates
    Z = a0 * M["A"] - s * M["Sx"] - c * M["Sy"]
    Zx = a0 * M["Sx"] - s * M["Ixx"] - c * M["Ixy"]
    Zy = a0 * M["Sy"] - s * M["Ixy"] - c * M["Iyy"]
    k = 1.0 - math.sin(friction_angle)
    force = k * density * gravity * np.maximum(Z, 0.0)
    ok = Z > 1e-12 * np.maximum(np.abs(M["A"]), 1e-300)
    safe = np.where(ok, Z, 1.0)
    pt = np.stack([Zx / safe, Zy / safe], axis=-1)
    if not np.all(ok):
        P = np.asarray(wall_polygon, float)
        sub = {key: val[~ok] for key, val in M.items()}
        pt[~ok] = polygon_centroid(P[~ok], sub)
    return force, pt


def payload_acceleration(
    centroid_tip: ArrayLike, orientation: ArrayLike, omega: ArrayLike, alpha: ArrayLike, tip_acceleration: ArrayLike
) -> NDArray[np.float64]:
    """World acceleration [m/s²] of the material point at the payload centroid, riding with the dipper.

    Rigid-body kinematics of the dipper: ``a = a_tip + alpha × r - omega² r`` with
    ``r = R(phi) c`` the world offset of the centroid from the tip, ``omega = theta1_dot`` and
    ``alpha = theta1_ddot`` (beta is constant). The drift of the centroid inside the dipper as it
    fills is not an acceleration of the carried material and is left out.
    """
    r = _rot(np.asarray(orientation, float), np.asarray(centroid_tip, float))
    w = np.asarray(omega, float)[..., None]
    al = np.asarray(alpha, float)[..., None]
    perp = np.stack([-r[..., 1], r[..., 0]], axis=-1)
    return np.asarray(tip_acceleration, float) + al * perp - w * w * r


# --------------------------------------------------------------------------------------------
# Result and pipeline
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DiggingLoads:
    """Digging loads along a trajectory (arrays of length n = len(t); SI units).

    Forces are the forces ON the dipper. "tip frame" = D-H frame 4 (x4 along the dipper bottom
    out through the lip, y4 towards the interior); "world" = frame 0.

    Attributes:
        t: [s] time (n,).
        cutting_resistance: F_r [N] (n,), magnitude, >= 0.
        cutting_tangential: F_t [N] (n,), tip-frame x4 component of the cutting force.
        cutting_normal: F_n [N] (n,), tip-frame y4 component of the cutting force.
        cutting_force: [N] (n, 2) world cutting force, ``-F_r`` along the unit tangent.
        cutting_point: [m] (n, 2) world point of application (the tip).
        cutting_angle: [rad] (n,) beta' used by the model.
        depth_of_cut: [m] (n,).
        swept_area: [m²] (n,) never decreasing.
        payload_mass: [kg] (n,) never decreasing, <= rated payload.
        payload_capped: bool (n,) True where the swept mass exceeds ``params.rated_payload``.
        payload_volume: [m³] (n,) bank volume of the payload (mass / density).
        payload_over_capacity: bool (n,) payload volume above ``params.dipper_capacity`` (heaped).
        payload_force: [N] (n, 2) world: weight ``(0, -m g)`` + f5 (if enabled) + f2 (if nonzero).
        payload_inertia: [N] (n, 2) world f5 = -m a_centroid (zeros unless ``include_f5``).
        payload_point: [m] (n, 2) world payload centroid.
        payload_centroid_tip: [m] (n, 2) payload centroid in the tip frame.
        payload_polygon_tip: [m] (n, 4, 2) payload polygon in the tip frame.
        dipper_weight: f6 = m3 g [N] (n,), report only (gravity on the link in the dynamics).
        side_wall_force: [N] (n,) at-rest thrust per side wall (normal to the wall).
        side_wall_point_tip: [m] (n, 2) its centre of pressure, tip frame.
        material: the :class:`~dipperdyn.materials.Material` used.
        c0: Zelenin C0 used. cutting_model: model name. f2: [N] f2 magnitude used.
    """

    t: NDArray[np.float64]
    cutting_resistance: NDArray[np.float64]
    cutting_tangential: NDArray[np.float64]
    cutting_normal: NDArray[np.float64]
    cutting_force: NDArray[np.float64]
    cutting_point: NDArray[np.float64]
    cutting_angle: NDArray[np.float64]
    depth_of_cut: NDArray[np.float64]
    swept_area: NDArray[np.float64]
    payload_mass: NDArray[np.float64]
    payload_capped: NDArray[np.bool_]
    payload_volume: NDArray[np.float64]
    payload_over_capacity: NDArray[np.bool_]
    payload_force: NDArray[np.float64]
    payload_inertia: NDArray[np.float64]
    payload_point: NDArray[np.float64]
    payload_centroid_tip: NDArray[np.float64]
    payload_polygon_tip: NDArray[np.float64]
    dipper_weight: NDArray[np.float64]
    side_wall_force: NDArray[np.float64]
    side_wall_point_tip: NDArray[np.float64]
    material: Material
    c0: float
    cutting_model: str
    f2: float = 0.0

    def to_dataframe(self):
        """Scalar series as a pandas DataFrame (SI column names with units)."""
        import pandas as pd

        return pd.DataFrame({
            "t": self.t, "F_r": self.cutting_resistance, "F_t": self.cutting_tangential,
            "F_n": self.cutting_normal, "F_cx": self.cutting_force[:, 0], "F_cy": self.cutting_force[:, 1],
            "depth_of_cut": self.depth_of_cut, "swept_area": self.swept_area,
            "payload_mass": self.payload_mass, "payload_capped": self.payload_capped,
            "F_px": self.payload_force[:, 0], "F_py": self.payload_force[:, 1],
            "payload_x": self.payload_point[:, 0], "payload_y": self.payload_point[:, 1],
            "side_wall_force": self.side_wall_force,
        })


def _check_positive(name: str, value, err=ParameterError, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) or not math.isfinite(value):
        raise err(f"digging_loads: {name} must be a finite number, got {value!r}")
    if value < 0 or (value == 0 and not allow_zero):
        raise err(f"digging_loads: {name} must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return float(value)


def digging_loads(
    params: ShovelParams,
    traj: trajectory.Trajectory,
    joints: kinematics.JointTrajectory,
    material: Material,
    c0: float | None = None,
    cutting_model: str = "zelenin",
    include_f5: bool = False,
    f2: float = 0.0,
) -> DiggingLoads:
    """Cutting, payload, side-wall and self-weight loads on the dipper along a dig.

    Args:
        params: shovel parameters (dipper width, profile, rated payload, dipper mass, gravity).
        traj: tip trajectory in frame 0 (``traj.x, traj.y`` is the tip).
        joints: joint motion along ``traj`` (:func:`dipperdyn.kinematics.solve`); its theta1 gives
            the tip-frame orientation ``theta1 + beta``.
        material: a :class:`Material` (a shipped name or TOML path is also accepted).
        c0: Zelenin C0; ``None`` takes ``material.c0``.
        cutting_model: ``"zelenin"`` (2.7) or ``"mckyes"`` (2.3).
        include_f5: add the payload inertia -m a_centroid to ``payload_force`` (off, section 3.2).
        f2: [N] magnitude of Hemami's f2 (material moving towards the bucket), applied at the
            payload centroid against the motion; 0 by default (section 3.2).

    Raises:
        MaterialError: c0 <= 0 or not finite, impossible material.
        ParameterError: unknown cutting model, negative f2.
        TrajectoryError: ``joints`` does not match ``traj``.
    """
    if not isinstance(material, Material):
        material = load_material(material)
    c0v = material.c0 if c0 is None else _check_positive("c0", c0, MaterialError)
    if material.density <= 0:  # pragma: no cover - Material validates; kept for duck-typed inputs
        raise MaterialError(f"digging_loads: material '{material.name}' density must be > 0, got {material.density!r}")
    model = str(cutting_model).lower()
    if model == "balovnev":
        raise ParameterError("digging_loads: cutting_model 'balovnev' is not implemented; use 'zelenin' or 'mckyes'")
    if model not in CUTTING_MODELS:
        raise ParameterError(f"digging_loads: unknown cutting_model {cutting_model!r} (choose from {', '.join(CUTTING_MODELS)})")
    f2v = _check_positive("f2", f2, allow_zero=True)
    n = traj.t.shape[0]
    q = np.asarray(joints.q, float)
    if q.shape != (n, 2) or np.asarray(joints.v).shape != (n, 2) or np.asarray(joints.a).shape != (n, 2):
        raise TrajectoryError(
            f"digging_loads: joint trajectory has {q.shape[0] if q.ndim else 0} points, trajectory '{traj.name}' has {n}"
        )
    if joints.t is not traj.t and not np.max(np.abs(np.asarray(joints.t) - traj.t)) <= 1e-9 * max(1.0, abs(float(traj.t[-1]))):
        raise TrajectoryError(f"digging_loads: joint trajectory times differ from trajectory '{traj.name}'")

    g = params.gravity
    W, L, H = params.dipper_width, params.dipper_inner_length, params.dipper_inner_height
    rho = material.density
    phi = q[:, 0] + params.dipper_angle
    tip = np.stack([traj.x, traj.y], axis=-1)

    # --- cutting resistance f3 + f4 ------------------------------------------------------------
    that = _unit_tangent(traj)
    d = depth_of_cut(traj, that)
    beta_c = cutting_angle(np.arctan2(that[:, 1], that[:, 0]), phi)
    if model == "zelenin":
        Fr = zelenin_resistance(d, W, beta_c, c0v)
    else:
        speed = np.hypot(traj.xd, traj.yd)
        Fr = mckyes_resistance(d, W, beta_c, material, speed=speed, gravity=g)
    Fr = np.where(d > 0, Fr, 0.0)
    Fc = -Fr[:, None] * that
    x4 = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    y4 = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
    Ft = np.einsum("ij,ij->i", Fc, x4)
    Fn = np.einsum("ij,ij->i", Fc, y4)

    # --- payload f1 ----------------------------------------------------------------------------
    A = swept_area(traj)
    m_raw = rho * W * A
    capped = m_raw > params.rated_payload
    m = np.minimum(m_raw, params.rated_payload)
    vol = m / rho
    over = vol > params.dipper_capacity * (1 + 1e-12)
    front, top_tip = fill_rectangle(vol / W, L, H)
    poly = _rectangle_vertices(front, top_tip, L)  # = fill_polygon(vol / W, L, H)
    M_poly = rectangle_moments(-L, front, 0.0, top_tip)  # = polygon_moments(poly), tested
    c_tip = polygon_centroid(poly, M_poly)
    c_tip[vol <= 0] = (-L, 0.5 * H)  # empty: back-plate midpoint
    p_world = tip + _rot(phi, c_tip)

    f5 = np.zeros((n, 2))
    if include_f5:
        a_c = payload_acceleration(c_tip, phi, joints.v[:, 0], joints.a[:, 0], np.stack([traj.xdd, traj.ydd], -1))
        f5 = -m[:, None] * a_c
    Fp = np.stack([np.zeros(n), -m * g], axis=-1) + f5
    if f2v:
        Fp = Fp - f2v * that

    # --- side walls ----------------------------------------------------------------------------
    # world heights relative to the tip are sin(phi) x4 + cos(phi) y4; over the rectangle
    # [-L, front] x [0, top_tip] the highest corner is max over x plus max over y
    sphi, cphi = np.sin(phi), np.cos(phi)
    top = np.maximum(-L * sphi, front * sphi) + np.maximum(cphi * top_tip, 0.0)
    if np.any(top_tip > H):  # heaped above the walls: only the part against the wall
        wall = poly.copy()
        wall[..., 1] = np.minimum(wall[..., 1], H)
        M_wall = rectangle_moments(-L, front, 0.0, np.minimum(top_tip, H))
    else:
        wall, M_wall = poly, M_poly
    Fs, ps = side_wall_thrust(wall, top, phi, rho, material.friction_angle, g, moments=M_wall)

    return DiggingLoads(
        t=traj.t, cutting_resistance=Fr, cutting_tangential=Ft, cutting_normal=Fn,
        cutting_force=Fc, cutting_point=tip, cutting_angle=beta_c, depth_of_cut=d, swept_area=A,
        payload_mass=m, payload_capped=capped, payload_volume=vol, payload_over_capacity=over,
        payload_force=Fp, payload_inertia=f5, payload_point=p_world, payload_centroid_tip=c_tip,
        payload_polygon_tip=poly, dipper_weight=np.full(n, params.dipper_mass * g),
        side_wall_force=Fs, side_wall_point_tip=ps, material=material, c0=c0v,
        cutting_model=model, f2=f2v,
    )
