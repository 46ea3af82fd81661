"""Finite-element SIF route: J-integral by the equivalent domain integral (issue 6, part 3).

The cracked body is meshed with gmsh (:mod:`.fem_mesh`), solved with
:class:`dipperdyn.stress.solve_static.StaticModel` (order-2 Lagrange field, no singular
elements) and post-processed here in NumPy: at the quadrature points of the cells near the
crack front the displacement gradient ``H = du_i/dx_k`` gives the strain, the stress
(isotropic Hooke) and the strain energy density ``W``, and the energy release rate of a
virtual crack advance ``q`` follows from the equivalent domain integral (EDI; de Lorenzi 1982,
Shih, Moran & Nakamura 1986, Anderson *Fracture Mechanics* 3rd ed. 7.2 and 7.4):

.. math::

    \\bar G = \\int_V \\left(\\sigma_{ij} u_{i,k} - W \\delta_{jk}\\right) q_{k,j}\\, dV,
    \\qquad \\bar G = \\int_{front} J(s)\\, q(s)\\cdot n(s)\\, ds,

with the vector field ``q(x) = f(r) g_k(s) n(s*)``: ``r`` the distance of ``x`` to the front,
``s*`` the arc length of the nearest front point, ``n`` the unit outward normal of the front in
the crack plane (direction of advance), ``f`` a C1 radial profile falling from 1 at the front
to 0 at the domain radius ``R`` and ``g_k`` a C1 bump over the two front intervals next to
node k (``g = 1`` for the straight fronts of the 2-D slabs). The gradient ``q_{k,j}`` is taken
by forward differences of this analytic field. With J piecewise linear on the front nodes the
bump integrals form a banded linear system for the nodal J (removes the smoothing of J over a
bump). Only the half y >= 0 is modelled (crack plane of symmetry), so the volume integral is
doubled. The field satisfies the conditions of a virtual extension: it vanishes on the outer
boundary, has no component normal to the crack plane, and is tangential to the free surface
z = 0 and to the symmetry plane x = 0 (the nearest front point of a point on those planes is
the front's end point, where n lies in the plane). Then ``K = sqrt(J E / (1 - nu^2))``
(plane strain, used at every front point including near the free surface, where the true
field is not plane strain).

``integral="interaction"`` (:func:`domain_interaction_k`; the default of
:func:`fem_submodel_crack`) replaces J by the mode-I interaction integral on the same domains:
signed, linear in the field, with the curved-front and free-surface terms.

Mesh and domains: the front element size is graded along the front by
:func:`~dipperdyn.fracture.fem_mesh.front_size_factor` (``front_size`` at the deepest point);
``n_domains`` radial radii ``R_d = (2 + 2 d) h_local`` (d = 1 .. n), all inside the uniformly
refined tube. ``K_I`` is the mean over the domains; the spread between them is reported
(``domain_spread``), as the dissertation did with its six ANSYS contours (Diss. 5.4.3.3,
7.3.1: contours 2-6 averaged). Accuracy tables: docs/fracture-fem.md.

Public functions: :func:`fem_surface_crack` (semi-elliptical surface crack in a plate),
:func:`fem_penny_crack` (embedded circular crack, exact ``2 sigma sqrt(a/pi)``),
:func:`fem_embedded_crack` (embedded elliptical crack, exact by Irwin),
:func:`fem_edge_crack` and :func:`fem_center_crack` (plane-strain strips vs Tada's handbook),
:func:`tada_edge_crack_f` / :func:`tada_center_crack_f`, :func:`fem_delta_k` (the SIF-source
factory registered as ``"fem"``), :func:`fem_submodel_crack` and the post-processing
:func:`domain_integral_j` / :func:`domain_interaction_k`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..errors import CrackError, ParameterError
from .fem_mesh import front_size_factor, plate_crack_mesh, slab_crack_mesh

__all__ = [
    "CrackFrontResult",
    "Crack2DResult",
    "fem_surface_crack",
    "fem_penny_crack",
    "fem_edge_crack",
    "fem_center_crack",
    "tada_edge_crack_f",
    "tada_center_crack_f",
    "penny_exact_k",
    "fem_embedded_crack",
    "embedded_ellipse_exact_k",
    "fem_delta_k",
    "loglog_delta_k",
    "fem_submodel_crack",
    "displacement_from_model",
    "domain_integral_j",
    "domain_interaction_k",
    "williams_mode_i_gradient",
    "station_grid",
    "EllipseFront",
    "LineFront",
]


# ------------------------------------------------------------------------------ references
def tada_edge_crack_f(alpha):
    """Tada's F(a/W) of a single edge crack in a strip under remote tension (free ends):
    ``K = F sigma sqrt(pi a)``; Tada, Paris & Irwin, *The Stress Analysis of Cracks Handbook*,
    2.10: ``F = sqrt(2/(pi al) tan(pi al/2)) [0.752 + 2.02 al + 0.37 (1 - sin(pi al/2))^3] /
    cos(pi al/2)``, better than 0.5 % for any al = a/W (long strip, h/W >= 1)."""
    al = np.asarray(alpha, float)
    x = np.pi * al / 2
    return np.sqrt(np.tan(x) / x) * (0.752 + 2.02 * al + 0.37 * (1 - np.sin(x)) ** 3) / np.cos(x)


def tada_center_crack_f(alpha):
    """Tada's F(a/W) of a centre crack 2a in a strip of width 2W under remote tension:
    ``F = (1 - 0.025 al^2 + 0.06 al^4) sqrt(sec(pi al / 2))`` (Tada 2.1, Feddersen form,
    0.1 % for any al; long strip h/W >= 3)."""
    al = np.asarray(alpha, float)
    return (1 - 0.025 * al**2 + 0.06 * al**4) / np.sqrt(np.cos(np.pi * al / 2))


def penny_exact_k(sigma: float, a: float) -> float:
    """Exact K_I = 2 sigma sqrt(a/pi) of a penny crack of radius a in an infinite body."""
    return 2.0 * sigma * math.sqrt(a / math.pi)


# ------------------------------------------------------------------------------ results
@dataclass(frozen=True)
class CrackFrontResult:
    """K_I along a 3-D crack front from the J-integral (equivalent domain integral).

    Attributes:
        phi: (n_phi,) parametric angles of the front stations [rad] (x = c cos phi,
            z = a sin phi; pi/2 the deepest point, 0 the free surface).
        K_I: (n_phi,) mode-I SIF [Pa·sqrt(m)], mean over the domains; sqrt(J E') with the
            sign of the crack opening (negative where the faces would overlap: a closing,
            compressive field, in which the linear model is not physical).
        K_I_per_domain: (n_domains, n_phi).
        J: (n_domains, n_phi) J-integral [J/m²].
        radii: (n_domains,) domain radii [m].
        domain_spread: max over stations of (max - min over domains) / mean.
        k_deepest: K_I at phi = pi/2 [Pa·sqrt(m)].
        n_dofs: displacement DOFs of the model; n_cells: tetrahedra.
        front_size: element size at the front [m].
        geometry: the plate and crack dimensions and loads used.
        timings: seconds for "mesh", "assemble", "solve", "j_integral", "total".
    """

    phi: np.ndarray
    K_I: np.ndarray
    K_I_per_domain: np.ndarray
    J: np.ndarray
    radii: np.ndarray
    domain_spread: float
    k_deepest: float
    n_dofs: int
    n_cells: int
    front_size: float
    geometry: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    def k_at(self, phi) -> np.ndarray:
        """K_I interpolated (linearly) at angles ``phi`` [rad] within the stations."""
        return np.interp(phi, self.phi, self.K_I)


@dataclass(frozen=True)
class Crack2DResult:
    """K_I at the tip of a plane-strain 2-D crack (slab model) and the handbook value."""

    K_I: float
    K_I_per_domain: np.ndarray
    J: np.ndarray
    radii: np.ndarray
    domain_spread: float
    K_ref: float
    n_dofs: int
    n_cells: int
    tip_size: float
    timings: dict = field(default_factory=dict)

    @property
    def error(self) -> float:
        """Relative error against the handbook value."""
        return self.K_I / self.K_ref - 1.0


# ------------------------------------------------------------------------------ fronts
class EllipseFront:
    """Elliptical front ``x = c cos th, z = a sin th`` in the plane y = 0: the quarter
    0 <= th <= pi/2 (``half=False``, quarter models) or the half 0 <= th <= pi
    (``half=True``: the whole front of a semi-elliptical surface crack, th = pi at x = -c).
    Arc length s from th = 0; ``theta_max`` is pi/2 or pi."""

    def __init__(self, a: float, c: float, half: bool = False):
        self.a, self.c, self.half = float(a), float(c), bool(half)
        self.theta_max = np.pi if self.half else np.pi / 2
        th = np.linspace(0.0, self.theta_max, 8001 if self.half else 4001)
        ds = np.hypot(self.c * np.sin(th), self.a * np.cos(th))
        s = np.r_[0.0, np.cumsum(0.5 * (ds[1:] + ds[:-1]) * np.diff(th))]
        self._th, self._s = th, s
        self.length = float(s[-1])

    def s_of(self, th):
        """Arc length [m] at parametric angle(s) ``th`` [rad]."""
        return np.interp(th, self._th, self._s)

    def theta_of(self, s):
        """Parametric angle [rad] at arc length(s) ``s`` [m]."""
        return np.interp(s, self._s, self._th)

    def project(self, P: np.ndarray):
        """Distance r, arc length s of the nearest front point and unit normal n (k, 3)."""
        r, th, n = self.project_theta(P)
        return r, self.s_of(th), n

    def project_theta(self, P: np.ndarray):
        """As :meth:`project`, with the parametric angle of the nearest front point [rad]."""
        if self.half:
            neg = P[:, 0] < 0.0
            Q = P.copy()
            Q[:, 0] = np.abs(Q[:, 0])
            r, th, n = self._project_quarter(Q)
            th = np.where(neg, np.pi - th, th)
            n[neg, 0] *= -1.0
            return r, th, n
        return self._project_quarter(P)

    def curvature(self, th) -> np.ndarray:
        """Curvature [1/m] of the front at parametric angle ``th``:
        ``a c / (c^2 sin^2 th + a^2 cos^2 th)^(3/2)`` (> 0: the normal n points outwards)."""
        th = np.asarray(th, float)
        return self.a * self.c / (self.c**2 * np.sin(th) ** 2 + self.a**2 * np.cos(th) ** 2) ** 1.5

    def _project_quarter(self, P: np.ndarray):
        a, c = self.a, self.c
        X, Y, Z = P[:, 0], P[:, 1], P[:, 2]
        th = np.arctan2(Z / a, X / c)
        th = np.clip(th, 0.0, np.pi / 2)
        k = a * a - c * c
        for _ in range(30):
            sn, cs = np.sin(th), np.cos(th)
            f = k * sn * cs + X * c * sn - Z * a * cs
            df = k * (cs * cs - sn * sn) + X * c * cs + Z * a * sn
            step = f / np.where(np.abs(df) > 1e-300, df, 1e-300)
            th = np.clip(th - np.clip(step, -0.3, 0.3), 0.0, np.pi / 2)
            if np.max(np.abs(step)) < 1e-13:
                break
        sn, cs = np.sin(th), np.cos(th)
        dx, dz = X - c * cs, Z - a * sn
        r = np.sqrt(dx * dx + dz * dz + Y * Y)
        nx, nz = a * cs, c * sn
        nn = np.hypot(nx, nz)
        n = np.zeros_like(P)
        n[:, 0], n[:, 2] = nx / nn, nz / nn
        return r, th, n


class LineFront:
    """Straight front along z through (x_tip, 0) advancing in +x (2-D slab of thickness dz)."""

    def __init__(self, x_tip: float, dz: float):
        self.x_tip, self.dz = float(x_tip), float(dz)
        self.length = self.dz

    def project(self, P: np.ndarray):
        r = np.hypot(P[:, 0] - self.x_tip, P[:, 1])
        n = np.zeros_like(P)
        n[:, 0] = 1.0
        return r, P[:, 2], n


def _radial(r, R):
    """C1 profile: 1 at r = 0 (zero slope), 0 for r >= R (smoothstep)."""
    u = np.clip(r / R, 0.0, 1.0)
    return 1.0 - u * u * (3.0 - 2.0 * u)


# ------------------------------------------------------------------------------ J integral
@lru_cache(maxsize=4)
def _grad_transposed(desc_tetra: bool) -> bool:
    """Whether StaticModel.displacement_gradient_qp returns du_j/dx_i (SfePy's ev_grad layout)
    instead of the documented du_i/dx_j: checked once on a tiny model with a linear field."""
    from ..stress.mesh import box_mesh
    from ..stress.solve_static import StaticModel

    m = box_mesh(1.0, 1.0, 1.0, 1, 1, 1, tetra=desc_tetra)
    M = StaticModel(m, 1.0, 0.3, {"xmin": "x", "ymin": "y", "zmin": "z"}, order=1)
    A = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]])
    G = M.displacement_gradient_qp((M.dof_coords @ A.T).ravel())[0, 0]
    if np.allclose(G, A):
        return False
    if np.allclose(G, A.T):
        return True
    raise RuntimeError("displacement_gradient_qp: unexpected layout")  # pragma: no cover


def station_grid(front, h: float, *, spacing: float = 6.0) -> np.ndarray:
    """Arc lengths of the front nodes of the piecewise-linear J(s): uniform in the parametric
    angle with step ``spacing * h / c`` (``h`` the deepest-point front size; with the graded
    mesh of :func:`~dipperdyn.fracture.fem_mesh.plate_crack_mesh` every interval spans about
    ``spacing`` local elements: shorter bumps pick up element-scale noise of the tetrahedral
    front, see docs/fracture-fem.md); at least 2 intervals."""
    tmax = getattr(front, "theta_max", np.pi / 2)
    n = max(2, int(math.ceil((np.pi / 2) / (spacing * h / front.c))))
    n = n * int(round(tmax / (np.pi / 2)))  # the half front: the same intervals mirrored
    return front.s_of(np.linspace(0.0, tmax, n + 1))


def _node_bump(s, nodes, k, smooth=True):
    """Bump of node k over its two neighbouring intervals: cos^2 (``smooth``) or linear hat."""
    out = np.zeros_like(s)
    sk = nodes[k]
    if k > 0:
        sl = nodes[k - 1]
        m = (s > sl) & (s <= sk)
        u = (sk - s[m]) / (sk - sl)
        out[m] = np.cos(0.5 * np.pi * u) ** 2 if smooth else 1 - u
    if k < len(nodes) - 1:
        sr = nodes[k + 1]
        m = (s >= sk) & (s < sr)
        u = (s[m] - sk) / (sr - sk)
        out[m] = np.cos(0.5 * np.pi * u) ** 2 if smooth else 1 - u
    if k == 0:
        out[s <= sk] = 1.0
    if k == len(nodes) - 1:
        out[s >= sk] = 1.0
    return out


def _hooke(eps, mu: float, lam: float):
    """Isotropic stress [Pa] of strains ``eps`` (k, 3, 3): ``2 mu eps + lam tr(eps) I``."""
    return 2 * mu * eps + lam * np.trace(eps, axis1=1, axis2=2)[:, None, None] * np.eye(3)


def _project_with_theta(front, P):
    """``front.project(P)`` = (r, s, n) and the parametric angle of the nearest point (None for
    a line front), from one projection."""
    if isinstance(front, LineFront):
        return front.project(P), None
    r, th, n = front.project_theta(P)
    return (r, front.s_of(th), n), th


def _aux_mode_i(front, P, mu: float, lam: float, nu: float, projection=None):
    """Auxiliary mode-I field (K_I = 1 Pa·sqrt(m)) at points ``P`` (k, 3) [m] for the
    interaction integral: displacement gradient ``H^aux_ij = du_i/dx_j`` and stress [Pa].

    The Williams plane-strain field is laid out in the plane normal to the front through each
    point's nearest front point (x1 along the advance direction n, x2 along the crack normal
    y), ``u^aux = u1(x1, x2) n(s) + u2(x1, x2) e_y``. On a front of curvature kappa the arc
    length scales as ``(1 + kappa x1) ds``, so the true gradient of this field is the rotated
    2-D gradient plus ``kappa u1 / (1 + kappa x1) t t`` (t the front tangent): the strain is
    that of a displacement field (compatible) and only equilibrium fails, by
    ``div sigma^aux`` (taken in :func:`_edi`). ``projection``: the result of
    :func:`_project_with_theta` for ``P``, if the caller has it."""
    (r, _, n), th = _project_with_theta(front, P) if projection is None else projection
    x2 = P[:, 1]
    if isinstance(front, LineFront):
        x1 = P[:, 0] - front.x_tip
        kap = np.zeros(len(P))
    else:
        outside = (P[:, 0] / front.c) ** 2 + (P[:, 2] / front.a) ** 2 >= 1.0
        x1 = np.sqrt(np.maximum(r * r - x2 * x2, 0.0))
        x1 = np.where(outside, x1, -x1)
        kap = front.curvature(th)
    ey = np.array([0.0, 1.0, 0.0])
    tv = np.cross(n, ey)
    T = np.stack([n, np.broadcast_to(ey, n.shape), tv], axis=2)  # columns e1, e2, e3
    G2, u1 = williams_mode_i_gradient(x1, x2, mu, nu, displacement=True)
    Hl = np.zeros((len(P), 3, 3))
    Hl[:, :2, :2] = G2
    # 1 + kappa x1 is the arc-length scale of the (x1, x2, s) coordinates; it vanishes on the
    # front's evolute (a set of measure zero) and is negative only behind the surface ends of
    # a strongly curved front, where the domain is larger than the radius of curvature (kept
    # as it is: the J-route comparisons in docs/fracture-fem.md include such domains)
    den = 1.0 + kap * x1
    Hl[:, 2, 2] = np.divide(kap * u1, den, out=np.zeros_like(den), where=den != 0.0)
    Ha = np.einsum("pia,pab,pjb->pij", T, Hl, T)
    return Ha, _hooke(0.5 * (Ha + np.swapaxes(Ha, 1, 2)), mu, lam)


def williams_mode_i_gradient(x1, x2, mu: float, nu: float, *, displacement: bool = False):
    """Displacement gradient ``du_a/dx_b`` (a, b = 1, 2) [1/sqrt(m) per unit K_I] of the
    plane-strain mode-I crack-tip field (Williams; Anderson, *Fracture Mechanics*, Table 2.2)
    for K_I = 1 Pa·sqrt(m), crack faces along x1 < 0, x2 = 0::

        u1 = sqrt(r / 2 pi) / (2 mu) cos(th/2) (kappa - cos th)
        u2 = sqrt(r / 2 pi) / (2 mu) sin(th/2) (kappa - cos th),   kappa = 3 - 4 nu,

    differentiated in closed form (polar chain rule). Returns shape (n, 2, 2), and u1 (n,)
    [m per unit K_I] with ``displacement=True``."""
    r = np.hypot(x1, x2)
    th = np.arctan2(x2, x1)
    kap = 3.0 - 4.0 * nu
    A = 1.0 / (2.0 * mu * math.sqrt(2.0 * math.pi))
    c2, s2, ct, st = np.cos(th / 2), np.sin(th / 2), np.cos(th), np.sin(th)
    sr = np.sqrt(r)
    f = kap - ct
    u1_r, u2_r = A * c2 * f / (2 * sr), A * s2 * f / (2 * sr)
    u1_t = A * sr * (-0.5 * s2 * f + c2 * st)
    u2_t = A * sr * (0.5 * c2 * f + s2 * st)
    G = np.empty((len(r), 2, 2))
    G[:, 0, 0] = u1_r * ct - u1_t * st / r
    G[:, 0, 1] = u1_r * st + u1_t * ct / r
    G[:, 1, 0] = u2_r * ct - u2_t * st / r
    G[:, 1, 1] = u2_r * st + u2_t * ct / r
    if displacement:
        return G, A * sr * c2 * f
    return G


#: Strang-Fix / Dunavant 7-point rule on the triangle (degree 5): barycentric points, weights.
_TRI7_A, _TRI7_B = 0.059715871789770, 0.470142064105115
_TRI7_C, _TRI7_D = 0.797426985353087, 0.101286507323456
_TRI7 = (np.array([[1 / 3, 1 / 3, 1 / 3],
                   [_TRI7_A, _TRI7_B, _TRI7_B], [_TRI7_B, _TRI7_A, _TRI7_B], [_TRI7_B, _TRI7_B, _TRI7_A],
                   [_TRI7_C, _TRI7_D, _TRI7_D], [_TRI7_D, _TRI7_C, _TRI7_D], [_TRI7_D, _TRI7_D, _TRI7_C]]),
         np.array([0.225] + [0.132394152788506] * 3 + [0.125939180544827] * 3))


def _surface_z0_points(model, Hall, X, Rmax, front):
    """Quadrature points, weights [m²] and FE displacement gradients on the boundary faces in
    the plane z = 0 within ``Rmax`` of the front (the free surface of a surface crack, or a
    symmetry plane, where the interaction integral's surface term vanishes). The gradient of
    an order-2 field on an affine tetrahedron is linear: it is fitted exactly to the cell's
    quadrature-point values and evaluated on the face."""
    cd = getattr(model, "cell_dofs", None)
    if cd is None:
        raise ParameterError("interaction integral: the field has no cell_dofs (use the J integral)")
    xv = model.dof_coords[np.asarray(cd)[:, :4]]  # (nc, 4, 3) vertices
    tol = 1e-9 * max(front.a, front.c) if hasattr(front, "a") else 1e-12
    onz = np.abs(xv[:, :, 2]) < tol
    pts, wts, grads = [], [], []
    for f in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
        cells = np.nonzero(onz[:, f].all(1))[0]
        if not len(cells):
            continue
        tri = xv[cells][:, f, :]  # (m, 3, 3)
        cen = tri.mean(1)
        size = np.linalg.norm(tri - cen[:, None, :], axis=2).max(1)
        near = front.project(cen)[0] < Rmax + size
        cells, tri = cells[near], tri[near]
        if not len(cells):
            continue
        area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        P = np.einsum("qa,mai->mqi", _TRI7[0], tri)  # (m, 7, 3)
        Xc, Hc = X[cells], Hall[cells]  # (m, nq, 3), (m, nq, 3, 3)
        xm = Xc.mean(1, keepdims=True)
        A = np.concatenate([np.ones(Xc.shape[:2] + (1,)), Xc - xm], axis=2)  # (m, nq, 4)
        AtA = np.einsum("mqa,mqb->mab", A, A)
        AtH = np.einsum("mqa,mqij->maij", A, Hc)
        C = np.linalg.solve(AtA[:, None, None], np.moveaxis(AtH, 1, -1)[..., None])[..., 0]
        Ap = np.concatenate([np.ones(P.shape[:2] + (1,)), P - xm], axis=2)  # (m, 7, 4)
        Hp = np.einsum("mqa,mija->mqij", Ap, C)
        pts.append(P.reshape(-1, 3))
        wts.append((area[:, None] * _TRI7[1][None, :]).reshape(-1))
        grads.append(Hp.reshape(-1, 3, 3))
    if not pts:
        return np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3, 3))
    return np.concatenate(pts), np.concatenate(wts), np.concatenate(grads)


def _edi(model, dofs, front, nodes, radii, symmetric_factor, integral):
    """Nodal equivalent domain integral of the J integrand (``integral="J"``, returns J
    [J/m²]) or of the mode-I interaction integrand (``"interaction"``, returns K_I [Pa·sqrt(m)]);
    shape (n_domains, n_nodes). See :func:`domain_integral_j` and
    :func:`domain_interaction_k`."""
    if integral not in ("J", "interaction"):
        raise ParameterError(f"domain integral: unknown integral {integral!r} "
                             "(use 'J' or 'interaction')")
    E, nu = model.E, model.nu
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    radii = np.asarray(radii, float)
    Rmax = float(radii.max())
    line = isinstance(front, LineFront)
    nodes = np.array([0.0]) if line else np.asarray(nodes, float)
    nn = len(nodes)
    Rdk = radii[:, None] * np.ones((1, nn)) if radii.ndim == 1 else radii
    if Rdk.shape[1] != nn:
        raise ParameterError(f"domain_integral_j: radii shape {radii.shape} does not match "
                             f"{nn} front nodes")
    X, w = model.qp_coords()
    nc, nq = w.shape
    P = X.reshape(-1, 3)
    r0, _, _ = front.project(P)
    sel = np.nonzero(r0 < Rmax * 1.0001)[0]
    cells = np.unique(sel // nq)
    Hall = model.displacement_gradient_qp(dofs)
    transposed = getattr(model, "grad_transposed", None)  # a non-SfePy field states its layout
    if transposed is None:
        transposed = _grad_transposed(model.desc == "3_4")
    if transposed:
        Hall = np.swapaxes(Hall, -1, -2)
    H = Hall.reshape(-1, 3, 3)[sel]
    surf = None
    if integral == "interaction":
        surf = _surface_z0_points(model, Hall.reshape(nc, nq, 3, 3), X, Rmax, front)
    del Hall
    Pp = P[sel]
    ww = w.reshape(-1)[sel]
    eye = np.eye(3)
    eps = 0.5 * (H + np.swapaxes(H, 1, 2))
    sig = _hooke(eps, mu, lam)
    hfd = 1e-5 * float(radii.min())
    proj0, th0 = _project_with_theta(front, Pp)
    proj = [proj0]
    for j in range(3):
        Q = Pp.copy()
        Q[:, j] += hfd
        proj.append(front.project(Q))
    r_b, s_b, n_b = proj[0]
    extra = None
    if integral == "J":
        # Eshelby-type tensor M_jk = sigma_ij u_i,k - W delta_jk ; integrand M_jk q_k,j
        Wd = 0.5 * np.einsum("pij,pij->p", sig, eps)
        M = np.einsum("pij,pik->pjk", sig, H) - Wd[:, None, None] * eye
    else:
        # M_jk = sigma_ij u^aux_i,k + sigma^aux_ij u_i,k - sigma^aux_il eps_il delta_jk; the
        # auxiliary field is compatible, so the only extra term of a curved front is
        # int div(sigma^aux)_i u_i,k q_k dV (divergence by central differences, step 1e-4 r)
        Ha, sig_a = _aux_mode_i(front, Pp, mu, lam, nu, projection=(proj0, th0))
        Wi = np.einsum("pij,pij->p", sig_a, eps)
        M = (np.einsum("pij,pik->pjk", sig, Ha) + np.einsum("pij,pik->pjk", sig_a, H)
             - Wi[:, None, None] * eye)
        dstep = 1e-4 * np.maximum(r_b, 1e-12)
        div_a = np.zeros((len(Pp), 3))
        for j in range(3):
            Q = Pp.copy()
            Q[:, j] += dstep
            sp = _aux_mode_i(front, Q, mu, lam, nu)[1]
            Q[:, j] -= 2 * dstep
            sm = _aux_mode_i(front, Q, mu, lam, nu)[1]
            div_a += (sp[:, :, j] - sm[:, :, j]) / (2 * dstep[:, None])
        extra = np.einsum("pi,pik->pk", div_a, H)  # (div sigma^aux)_i u_i,k
        # surface term on z = 0 (traction-free surface of a surface crack, m = -e_z):
        # + int_S sigma^aux_iz u_i,k q_k dA (the FE traction is zero there, q_z = 0)
        Ps, ws, Hs = surf
        if len(Ps):
            proj_s = _project_with_theta(front, Ps)
            sig_s = _aux_mode_i(front, Ps, mu, lam, nu, projection=proj_s)[1]
            rs, ss, ns = proj_s[0]
        else:
            sig_s, rs, ss, ns = np.zeros((0, 3, 3)), np.zeros(0), np.zeros(0), np.zeros((0, 3))
        surf_vec = np.einsum("pi,pik->pk", sig_s[:, :, 2], Hs)
    G = np.zeros((len(radii), nn))
    for d in range(len(radii)):
        for k in range(nn):
            R = Rdk[d, k]
            if line:
                idx = np.nonzero(r_b < R)[0]
            else:
                lo = nodes[max(k - 1, 0)] - hfd * 10
                hi = nodes[min(k + 1, nn - 1)] + hfd * 10
                idx = np.nonzero((r_b < R) & (s_b >= lo) & (s_b <= hi))[0]
            qs = []
            for r, s, n in proj:
                g = 1.0 if line else _node_bump(s[idx], nodes, k)
                qs.append((_radial(r[idx], R) * g)[:, None] * n[idx])
            dq = np.stack([(qs[j + 1] - qs[0]) / hfd for j in range(3)], axis=2)  # [p, k, j]
            val = np.einsum("pjk,pkj->p", M[idx], dq)
            if extra is not None:
                val = val + np.einsum("pk,pk->p", extra[idx], qs[0])
            G[d, k] = symmetric_factor * np.sum(ww[idx] * val)
            if extra is not None and len(Ps):
                if line:
                    js = np.nonzero(rs < R)[0]
                else:
                    js = np.nonzero((rs < R) & (ss >= lo) & (ss <= hi))[0]
                g = 1.0 if line else _node_bump(ss[js], nodes, k)
                qsurf = (_radial(rs[js], R) * g)[:, None] * ns[js]
                G[d, k] += symmetric_factor * np.sum(ws[js] * np.einsum("pk,pk->p", surf_vec[js], qsurf))
    if line:
        J = G / front.dz
    else:
        sf = np.linspace(0.0, front.length, 20001)
        Nm = np.stack([_node_bump(sf, nodes, m, smooth=False) for m in range(nn)])
        gk = np.stack([_node_bump(sf, nodes, k) for k in range(nn)])
        A = np.trapezoid(gk[:, None, :] * Nm[None, :, :], sf, axis=2)
        J = np.linalg.solve(A, G.T).T
    if integral == "interaction":
        J = J * E / (2.0 * (1.0 - nu * nu))  # I = 2 K_I K_aux / E', K_aux = 1
    return J, {"n_qp": int(len(sel)), "n_cells_domain": int(len(cells)), "nodes": nodes}


def domain_integral_j(model, dofs, front, nodes, radii, *, symmetric_factor: float = 2.0):
    """J [J/m²] at the front nodes, shape (n_domains, n_nodes), by the equivalent domain
    integral.

    For a curved front the virtual extension of node k is ``q = f_R(r) g_k(s) n`` with ``g_k``
    a C1 bump over the two intervals next to node k; with J(s) piecewise linear on the nodes
    (hats N_m), ``Gbar_k = sum_m J_m ∫ g_k N_m ds``, a banded system solved for the nodal J
    (the usual EDI smoothing of J over the bump is thereby removed).

    Args:
        model: a :class:`~dipperdyn.stress.solve_static.StaticModel`, or any solved field
            with ``E``, ``nu``, ``qp_coords()``, ``displacement_gradient_qp(dofs)``,
            ``dof_coords`` and ``grad_transposed`` (the scikit-fem adapter of
            :mod:`~dipperdyn.fracture.fem_qp`).
        dofs: its DOF vector of the solved case.
        front: :class:`EllipseFront` or :class:`LineFront` (one node, g = 1).
        nodes: arc lengths of the front nodes (:func:`station_grid`; ignored for a line).
        radii: radial domain radii [m], (n_domains,) or per node (n_domains, n_nodes).
        symmetric_factor: 2 for a half model about the crack plane.
    """
    return _edi(model, dofs, front, nodes, radii, symmetric_factor, "J")


def domain_interaction_k(model, dofs, front, nodes, radii, *, symmetric_factor: float = 2.0):
    """Signed K_I [Pa·sqrt(m)] at the front nodes, shape (n_domains, n_nodes), by the
    mode-I interaction integral (Yau, Wang & Corten 1980; Shih & Asaro 1988; Anderson 7.4.3)
    in the same equivalent-domain form and with the same q-field as :func:`domain_integral_j`:

    .. math::

        \bar I = \int_V \left(\sigma_{ij} u^{aux}_{i,k} + \sigma^{aux}_{ij} u_{i,k}
                 - \sigma^{aux}_{il} \varepsilon_{il} \delta_{jk}\right) q_{k,j}\, dV,
        \qquad I = \frac{2 K_I K_I^{aux}}{E'}, \quad E' = \frac{E}{1 - \nu^2},

    with the auxiliary plane-strain Williams mode-I field (:func:`williams_mode_i_gradient`,
    K_I^aux = 1) laid out in the plane normal to the front at each point's nearest front point.
    Two more terms make it exact on a curved front that meets a free surface: the auxiliary
    field's gradient includes the curvature term (so its strain is compatible) and
    ``+ ∫ (div sigma^aux)_i u_i,k q_k dV`` takes its lack of equilibrium; on the plane z = 0
    (the free surface of a surface crack) ``+ ∫ sigma^aux_iz u_i,k q_k dA`` takes the
    auxiliary traction there (zero on the symmetry planes of the embedded and slab models).
    Linear in the solved field, so it keeps the sign of K_I (a closing field gives K_I < 0
    without the opening test the J route needs) and a non-singular part of the field enters
    linearly, not squared. Arguments as :func:`domain_integral_j`.
    """
    return _edi(model, dofs, front, nodes, radii, symmetric_factor, "interaction")


def _front_k(model, dofs, front, h, radii, phi, E, nu, graded=True, integral="J"):
    """J and K (n_domains, n_phi) at angles ``phi`` from the nodal values on the front; the
    radial domain radii scale with the local front size (``radii`` are those at the deepest
    point). ``integral="J"``: K = sqrt(J E') with the sign of the crack opening;
    ``"interaction"``: K from :func:`domain_interaction_k` (signed), J = K^2 / E'."""
    nodes = station_grid(front, h)
    th = front.theta_of(nodes)
    fac = front_size_factor(th, front.a, front.c) if graded else np.ones_like(th)
    sq = front.s_of(phi)
    vals, info = _edi(model, dofs, front, nodes, np.outer(radii, fac), 2.0, integral)
    at_phi = np.stack([np.interp(sq, nodes, v) for v in vals])
    if integral == "interaction":
        info = {**info, "K_nodes": vals, "integral": "interaction"}
        return at_phi * at_phi * (1 - nu * nu) / E, at_phi, info
    sign = _opening_sign(model, dofs, front, phi, h * front_size_factor(phi, front.a, front.c))
    info = {**info, "J_nodes": vals, "opening_sign": sign, "integral": "J"}
    return at_phi, _k_from_j(at_phi, E, nu) * sign[None, :], info


def _opening_sign(model, dofs, front, phi, h_loc):
    """+1 where the crack faces open (u_y > 0 on the face y = 0 of the half model, mean over
    the face nodes within 4 local element sizes of the front point), -1 where they overlap:
    J alone cannot tell an opening from a closing (compressive) field, K_I gets this sign."""
    x = model.dof_coords
    u = np.asarray(dofs).reshape(-1, 3)
    a, c = front.a, front.c
    tol = 1e-9 * max(a, c)
    face = np.nonzero((np.abs(x[:, 1]) < tol) & ((x[:, 0] / c) ** 2 + (x[:, 2] / a) ** 2 < 1 - 1e-9))[0]
    out = np.ones(len(phi))
    if not len(face):
        return out
    xf, uf = x[face], u[face, 1]
    for i, (p, hl) in enumerate(zip(np.atleast_1d(phi), np.atleast_1d(h_loc))):
        pf = np.array([c * np.cos(p), 0.0, a * np.sin(p)])
        near = np.linalg.norm(xf - pf, axis=1) < 4 * hl
        if np.any(near) and np.sum(uf[near]) < 0:
            out[i] = -1.0
    return out


def _k_from_j(J, E, nu):
    """Plane-strain K = sqrt(J E / (1 - nu^2)) (J < 0 from round-off -> 0)."""
    return np.sqrt(np.maximum(J, 0.0) * E / (1 - nu * nu))


def _spread(K):
    """Max over stations of (max - min over domains) / |mean|; a station where every domain
    gives exactly K = 0 (an unloaded field) has spread 0, not 0/0."""
    K = np.atleast_2d(K)
    rng, mean = K.max(0) - K.min(0), np.abs(K.mean(0))
    out = np.divide(rng, mean, out=np.zeros_like(rng), where=mean > 0)
    out[(mean == 0) & (rng > 0)] = np.inf
    return float(np.max(out))


def _default_radii(h, n_domains):
    if int(n_domains) < 1:
        raise ParameterError(f"n_domains must be >= 1, got {n_domains!r}")
    return h * (2.0 + 2.0 * np.arange(1, int(n_domains) + 1))


# ------------------------------------------------------------------------------ 3-D cracks
DIRECT_DOFS = 30_000
"""``solver="auto"`` of the 3-D crack models: PyPardiso up to this many DOFs, AMG-CG above.
On the compact order-2 tetrahedral crack meshes pyamg smoothed aggregation (rigid-body near
null space, CG) is faster than the PyPardiso factorization at every size measured, with the
same K to 5 digits: solve 2.0 s against 3.1-3.5 s at 52k DOFs, 3.9 s against 6.8-7.4 s at 90k,
12 s against 21 s at 192k (third session); the 2-D slabs (about 19k DOFs) stay direct."""


def _estimate_dofs(mesh, order):
    """3 x (vertices + edges) of a tetrahedral mesh (edges ~ vertices + cells, Euler)."""
    nv = len(mesh.points)
    nt = sum(len(b.data) for b in mesh.cells if b.type == "tetra")
    return 3 * (nv + (nv + nt if order >= 2 else 0))


def _solve_3d(mesh, E, nu, fixed, tractions, order, solver):
    from ..stress.solve_static import StaticModel

    t0 = time.perf_counter()
    if solver == "auto":
        solver = "direct" if _estimate_dofs(mesh, order) <= DIRECT_DOFS else "amg"
    model = StaticModel(mesh, E, nu, fixed, order=order, solver=solver)
    t1 = time.perf_counter()
    F = model.load_vector(tractions)
    dofs = model.solve_dofs(F)
    t2 = time.perf_counter()
    return model, dofs, {"assemble": t1 - t0, "solve": t2 - t1}


def _surface_crack_setup(t, b, a, c, sigma_t, sigma_b, front_size, n_domains, phi, length,
                         far_size, where: str) -> dict:
    """Checked dimensions, front size h, domain radii, plate half-length L, far size,
    stations phi and the gmsh mesh of the plate surface-crack models (:func:`fem_surface_crack` and the
    quarter-point cross-check :func:`~dipperdyn.fracture.fem_qp.fem_surface_crack_qp`)."""
    if b is None or a is None or c is None:
        raise ParameterError(f"{where}: t, b, a and c are required")
    t, b, a, c = (float(v) for v in (t, b, a, c))
    for nm, v in (("t", t), ("b", b), ("a", a), ("c", c)):
        if not (np.isfinite(v) and v > 0):
            raise CrackError(f"{where}: {nm} must be > 0, got {v!r}")
    if a >= 0.9 * t:
        raise CrackError(f"{where}: a/t = {a / t:.3g} too deep for this model (< 0.9)")
    if c >= 0.8 * b:
        raise CrackError(f"{where}: c/b = {c / b:.3g} too wide for this model (< 0.8)")
    if not (np.isfinite(sigma_t) and np.isfinite(sigma_b)):
        raise ParameterError(f"{where}: sigma_t and sigma_b must be finite [Pa], got "
                             f"{sigma_t!r}, {sigma_b!r}")
    if sigma_t == 0.0 and sigma_b == 0.0:
        raise ParameterError(f"{where}: give sigma_t and/or sigma_b (both are zero)")
    if front_size is not None and not (np.isfinite(front_size) and front_size > 0):
        raise ParameterError(f"{where}: front_size must be > 0 [m], got {front_size!r}")
    h = float(front_size or min(a, c) / 12)
    radii = _default_radii(h, n_domains)
    if radii.max() > 0.9 * min(t - a, a, c):
        raise CrackError(f"{where}: largest domain radius {radii.max():.3g} m does not fit "
                         f"in the ligament/crack (t - a = {t - a:.3g}, a = {a:.3g}); use a smaller "
                         "front_size or fewer domains")
    if phi is None:
        phi = np.deg2rad([5, 10, 15, 22.5, 30, 45, 60, 75, 90])
    phi = np.unique(np.r_[np.asarray(phi, float).ravel(), np.pi / 2])
    if not np.all(np.isfinite(phi)) or np.any(phi < 0) or np.any(phi > np.pi / 2):
        raise ParameterError(f"{where}: phi must lie in [0, pi/2]")
    L = float(length or max(b, 2.5 * t, 3 * c))
    far = float(far_size or min(t, c + t) / 3)
    mesh = plate_crack_mesh(t, b, L, a, c, h, far_size=far, tube_radius=1.05 * radii.max())
    return {"t": t, "b": b, "a": a, "c": c, "h": h, "radii": radii, "L": L, "far": far,
            "phi": phi, "mesh": mesh}


def fem_surface_crack(
    t, b=None, a=None, c=None, sigma_t: float = 0.0, sigma_b: float = 0.0, E: float = 230e9,
    nu: float = 0.3, front_size: float | None = None, n_domains: int = 3, order: int = 2, *,
    phi=None, length: float | None = None, far_size: float | None = None,
    solver: str = "auto", integral: str = "J", **factory_options,
) -> CrackFrontResult:
    """K_I along a semi-elliptical surface crack in a plate under tension and/or bending.

    Quarter model (symmetry planes x = 0 and y = 0) of the plate ``[-b, b] x [-length, length]
    x [0, t]`` with the crack on the surface z = 0, depth ``a`` (z), half-length ``c`` (x);
    remote stress ``sigma_yy = sigma_t + sigma_b (1 - 2 z / t)`` on the far end (Newman-Raju's
    tension S_t and bending S_b, positive = tension on the cracked surface).

    Args:
        t: plate thickness [m]; b: half-width [m]; a, c: crack depth and half-length [m].
        sigma_t, sigma_b: remote membrane and outer-fibre bending stress [Pa].
        E, nu: elastic constants (K from J in plane strain).
        front_size: element size at the front (default ``min(a, c) / 12``).
        n_domains: number of domain radii (``(2 + 2 d) * front_size``).
        order: Lagrange order of the displacement field (2).
        phi: parametric angles of the stations [rad] (default 5, 10, 15, 22.5, 30, 45, 60, 75,
            90 degrees); pi/2 is always added.
        length: half-length of the plate (default ``max(b, 2.5 t, 3 c)``).
        far_size: element size far from the crack (default ``min(t, c + t) / 3``).
        solver: see :class:`~dipperdyn.stress.solve_static.StaticModel`.
        integral: ``"J"`` (default: K = sqrt(J E') with the sign of the crack opening)
            or ``"interaction"`` (:func:`domain_interaction_k`, signed K_I).

    As a SIF-source factory (the ``"fem"`` registry entry calls this function with a
    :class:`~dipperdyn.fracture.crack.Crack` first): ``fem_surface_crack(crack, **options)``
    returns :func:`fem_delta_k` ``(crack, **options)``.
    """
    if hasattr(t, "thickness") and hasattr(t, "aspect"):  # called as a SIF-source factory
        return fem_delta_k(t, **factory_options)
    if factory_options:
        raise ParameterError(f"fem_surface_crack: unknown options {sorted(factory_options)}")
    T0 = time.perf_counter()
    s = _surface_crack_setup(t, b, a, c, sigma_t, sigma_b, front_size, n_domains, phi, length,
                             far_size, "fem_surface_crack")
    t, b, a, c, h, radii, L, far, phi, mesh = (
        s[k] for k in ("t", "b", "a", "c", "h", "radii", "L", "far", "phi", "mesh"))
    tm = time.perf_counter() - T0
    st, sb = float(sigma_t), float(sigma_b)

    def traction(x, _st=st, _sb=sb, _t=t):
        out = np.zeros((len(x), 3))
        out[:, 1] = _st + _sb * (1.0 - 2.0 * x[:, 2] / _t)
        return out

    fixed = {"sym_x": "x", "ligament": "y", "pin": "yz"}
    model, dofs, tms = _solve_3d(mesh, E, nu, fixed, {"load": traction}, order, solver)
    front = EllipseFront(a, c)
    t3 = time.perf_counter()
    J, K, info = _front_k(model, dofs, front, h, radii, phi, E, nu, integral=integral)
    tj = time.perf_counter() - t3
    Km = K.mean(0)
    timings = {"mesh": tm, **tms, "j_integral": tj, "total": time.perf_counter() - T0}
    geom = {"t": t, "b": b, "a": a, "c": c, "length": L, "sigma_t": st, "sigma_b": sb,
            "E": E, "nu": nu, "far_size": far, **info}
    return CrackFrontResult(
        phi=phi, K_I=Km, K_I_per_domain=K, J=J, radii=radii, domain_spread=_spread(K),
        k_deepest=float(Km[-1]), n_dofs=int(model.n_dof), n_cells=int(model.n_cells),
        front_size=h, geometry=geom, timings=timings,
    )


def embedded_ellipse_exact_k(sigma: float, a: float, c: float, phi):
    """Exact K_I of an elliptical crack (semi-axes a <= c) in an infinite body under remote
    tension (Irwin 1962): ``sigma sqrt(pi a) / E(k) (sin^2 phi + (a/c)^2 cos^2 phi)^(1/4)``,
    E(k) the complete elliptic integral of the second kind, k^2 = 1 - (a/c)^2."""
    from scipy.special import ellipe

    r = min(a, c) / max(a, c)
    phi = np.asarray(phi, float)
    if a > c:
        phi = np.pi / 2 - phi
    ang = (np.sin(phi) ** 2 + r * r * np.cos(phi) ** 2) ** 0.25
    return sigma * np.sqrt(np.pi * min(a, c)) / ellipe(1 - r * r) * ang


def _embedded_crack_setup(a, c, front_size, n_domains, box, far_size, phi, where: str) -> dict:
    """Checked semi-axes, front size h, domain radii, block half-side, stations phi and the
    gmsh mesh of the embedded-crack models (:func:`fem_embedded_crack` and
    :func:`~dipperdyn.fracture.fem_qp.fem_embedded_crack_qp`)."""
    a, c = float(a), float(c)
    if not (a > 0 and c > 0):
        raise CrackError(f"{where}: a and c must be > 0, got {a!r}, {c!r}")
    h = float(front_size or min(a, c) / 12)
    radii = _default_radii(h, n_domains)
    if radii.max() > 0.9 * min(a, c):
        raise CrackError(f"{where}: domain radius exceeds the crack size; refine")
    Lb = box * max(a, c)
    far = float(far_size or max(a, c))
    mesh = plate_crack_mesh(Lb, Lb, Lb, a, c, h, far_size=far, tube_radius=1.05 * radii.max(),
                            pin=False)
    if phi is None:
        phi = np.deg2rad([0, 5, 10, 15, 22.5, 30, 45, 60, 75, 90])
    phi = np.unique(np.r_[np.asarray(phi, float).ravel(), np.pi / 2])
    return {"a": a, "c": c, "h": h, "radii": radii, "box": Lb, "phi": phi, "mesh": mesh}


def fem_embedded_crack(
    a: float, c: float, sigma: float = 100e6, E: float = 230e9, nu: float = 0.3,
    front_size: float | None = None, n_domains: int = 3, order: int = 2, *,
    box: float = 10.0, far_size: float | None = None, phi=None, solver: str = "auto",
    integral: str = "J",
) -> CrackFrontResult:
    """Embedded elliptical crack (semi-axes ``a`` along z, ``c`` along x) at the centre of a
    block of half-side ``box * max(a, c)`` under remote tension ``sigma`` (eighth model: planes
    x = 0, y = 0 (crack plane), z = 0 symmetric). Exact (infinite body):
    :func:`embedded_ellipse_exact_k`; the finite block adds about +0.1 % at box = 10.
    ``integral``: ``"J"`` or ``"interaction"`` (see :func:`fem_surface_crack`)."""
    T0 = time.perf_counter()
    s = _embedded_crack_setup(a, c, front_size, n_domains, box, far_size, phi,
                              "fem_embedded_crack")
    a, c, h, radii, Lb, phi, mesh = (s[k] for k in ("a", "c", "h", "radii", "box", "phi", "mesh"))
    tm = time.perf_counter() - T0
    fixed = {"sym_x": "x", "ligament": "y", "surface": "z"}
    model, dofs, tms = _solve_3d(mesh, E, nu, fixed, {"load": (0.0, float(sigma), 0.0)}, order, solver)
    front = EllipseFront(a, c)
    t3 = time.perf_counter()
    J, K, info = _front_k(model, dofs, front, h, radii, phi, E, nu, integral=integral)
    tj = time.perf_counter() - t3
    Km = K.mean(0)
    timings = {"mesh": tm, **tms, "j_integral": tj, "total": time.perf_counter() - T0}
    return CrackFrontResult(
        phi=phi, K_I=Km, K_I_per_domain=K, J=J, radii=radii, domain_spread=_spread(K),
        k_deepest=float(Km[-1]), n_dofs=int(model.n_dof), n_cells=int(model.n_cells),
        front_size=h, geometry={"a": a, "c": c, "box": Lb, "sigma_t": float(sigma), **info},
        timings=timings,
    )


def fem_penny_crack(
    a: float, sigma: float = 100e6, E: float = 230e9, nu: float = 0.3,
    front_size: float | None = None, n_domains: int = 3, order: int = 2, *,
    box: float = 10.0, far_size: float | None = None, solver: str = "auto",
    integral: str = "J",
) -> CrackFrontResult:
    """Penny crack of radius ``a`` at the centre of a cube of half-side ``box * a`` under remote
    tension ``sigma`` (:func:`fem_embedded_crack` with c = a). Exact (infinite body):
    :func:`penny_exact_k`; the finite cube adds about +0.1 % at box = 10."""
    return fem_embedded_crack(a, a, sigma, E, nu, front_size, n_domains, order, box=box,
                              far_size=far_size, phi=np.deg2rad([0, 15, 30, 45, 60, 75, 90]),
                              solver=solver, integral=integral)


# ------------------------------------------------------------------------------ submodel
def displacement_from_model(model, dofs, close_limit: float = 0.1):
    """Displacement callable ``points (n, 3) -> (n, 3)`` of a solved global
    :class:`~dipperdyn.stress.solve_static.StaticModel` (e.g. the dipper's
    ``DipperStressModel.model`` with ``dofs = U @ C_row``), for :func:`fem_submodel_crack`.

    The submodel's plate faces lie on the global plate's surfaces, and round-off or a slightly
    tilted plate puts some of their points just outside the global body: points outside by at
    most ``close_limit`` of the nearest cell's size are extrapolated from that cell (0.1 by
    default); farther ones give NaN, which the submodel reports as an error."""
    dofs = np.asarray(dofs, float)
    return lambda pts: model.evaluate_at(dofs, np.asarray(pts, float), close_limit=close_limit)


def _frame(e_length, e_depth):
    ex = np.asarray(e_length, float)
    ex = ex / np.linalg.norm(ex)
    ez = np.asarray(e_depth, float)
    ez = ez - ez.dot(ex) * ex
    nz = np.linalg.norm(ez)
    if not (np.isfinite(nz) and nz > 1e-9):
        raise ParameterError("fem_submodel_crack: e_depth must not be parallel to e_length")
    ez = ez / nz
    ey = np.cross(ez, ex)
    return np.column_stack([ex, ey, ez])


def _remove_rigid_motion(p: np.ndarray, u: np.ndarray, half: bool) -> tuple[np.ndarray, dict]:
    """Least-squares rigid motion of the symmetrised boundary displacements removed.

    Args:
        p: (n, 3) boundary points in the local crack frame [m].
        u: (n, 3) symmetrised displacements there, local frame [m].
        half: half model (modes: translations x and z, rotation about y, i.e. those that keep
            u_y = 0 on the crack plane and survive ``u_y`` odd / ``u_x, u_z`` even in y) or the
            quarter model (also x-mirrored: only the z translation survives).

    Returns:
        ``(u - u_rigid, info)`` with ``info = {"centroid": (3,) [m], "translation": (3,) [m],
        "rotation_y": [rad]}``; ``u_rigid = translation + rotation_y * e_y x (p - centroid)``.
    """
    p0 = p.mean(0)
    d = p - p0
    n = len(p)
    cols = [np.tile([0.0, 0.0, 1.0], (n, 1))]  # t_z
    if half:
        cols.append(np.tile([1.0, 0.0, 0.0], (n, 1)))  # t_x
        cols.append(np.c_[d[:, 2], np.zeros(n), -d[:, 0]])  # e_y x d
    A = np.stack([c.ravel() for c in cols], axis=1)
    coef = np.linalg.lstsq(A, u.ravel(), rcond=None)[0]
    rig = (A @ coef).reshape(n, 3)
    tr = np.array([coef[1] if half else 0.0, 0.0, coef[0]])
    info = {"centroid": p0, "translation": tr, "rotation_y": float(coef[2]) if half else 0.0}
    return u - rig, info


def submodel_half_extent(c: float, t: float) -> float:
    """Default half extent W = L [m] of the submodel block: ``max(3 c, 2 t)``."""
    return max(3 * c, 2 * t)


def fem_submodel_crack(
    displacement, t: float, a: float, c: float, *, origin=(0.0, 0.0, 0.0),
    e_length=(1.0, 0.0, 0.0), e_depth=(0.0, 0.0, 1.0), W: float | None = None,
    L: float | None = None, E: float = 230e9, nu: float = 0.3, front_size: float | None = None,
    n_domains: int = 3, order: int = 2, phi=None, far_size: float | None = None,
    solver: str = "auto", half: bool = True, remove_rigid: bool = True,
    integral: str = "interaction",
) -> CrackFrontResult:
    """Surface crack in a submodel driven by the displacement field of a global solution.

    The submodel is a plate block around the crack site: local frame x along ``e_length``
    (crack length), z along ``e_depth`` (from the cracked surface into the plate, the surface
    through ``origin``), y = z × x (normal to the crack plane); extent ``[-W, W] x [-L, L] x
    [0, t]`` [m] (defaults ``max(3 c, 2 t)``), crack centred at ``origin``. The global
    displacement (``displacement(points_global) -> u_global`` [m], see
    :func:`displacement_from_model`) is evaluated at the cut faces, rotated into the local
    frame and symmetrised about the crack plane,

        u_sym(x, y, z) = 1/2 sum_{sy = ±1} diag(1, sy, 1) u(x, sy y, z),

    which keeps the mode-I (opening) part, removes modes II/III and the rigid motions that
    would open the crack plane; the *half* model (symmetry plane y = 0 only, the whole crack
    -c <= x <= c) then carries these displacements on the cut faces x = ±W and y = L (lift
    ``F = -K u_b``, the faces held) with the plate surfaces z = 0, t free. A stress gradient
    along the crack length is kept: K_I is reported along the whole front, ``phi`` from 0
    (the end x = +c) over pi/2 (deepest point) to pi (the end x = -c).

    ``half=False`` is the cheaper quarter model of the earlier version: the field is also
    symmetrised about the crack's mid-plane (``1/4 sum_{sx, sy} diag(sx, sy, 1) u(sx x, sy y,
    z)``), which averages the two crack ends (only right for a field symmetric in x); phi then
    runs from 0 to pi/2.

    The rigid motion that survives the symmetrisation (half model: translations along x and z
    and the rotation about the crack normal y; quarter model: the z translation) is fitted to
    the boundary displacements by least squares and removed (``remove_rigid``). It changes no
    stress, but the J integrand ``sigma_ij u_i,k q_k,j`` sees the rotation through ``u_i,k``:
    its contribution vanishes in the continuum, not in the discretisation, and a global
    dipper displacement carries rotations ~100 times its strains (see docs/fracture-fem.md,
    "Submodel route": up to 8 % error on the outermost domain without the removal).

    Args:
        displacement: callable ``(n, 3) global points [m] -> (n, 3) displacements [m]``.
        t: plate thickness [m]; a: crack depth [m]; c: half surface length [m].
        origin: crack centre on the cracked surface, global coordinates [m].
        e_length, e_depth: global directions of the crack length and of the depth.
        W, L: half extents of the block along x and y [m].
        E: Young's modulus [Pa]; nu: Poisson's ratio (K from J in plane strain).
        front_size: element size at the deepest point of the front [m] (default min(a, c)/12).
        n_domains: number of domain radii; order: Lagrange order of the field.
        phi: parametric angles of the stations [rad] (default 5 ... 175 degrees, or 5 ... 90
            for ``half=False``); pi/2 is always added.
        far_size: element size far from the crack [m].
        solver: see :class:`~dipperdyn.stress.solve_static.StaticModel`.
        half: half model (default) or the x-symmetrised quarter model.
        remove_rigid: remove the rigid motion of the boundary displacements (default; False
            only for comparison). The removed part is reported in
            ``geometry["rigid_removed"]`` (local frame: ``translation`` [m] about the
            boundary-node centroid ``centroid`` [m], ``rotation_y`` [rad]).
        integral: ``"interaction"`` (default: :func:`domain_interaction_k`, signed K_I, linear
            in the field) or ``"J"`` (K = sqrt(J E') with the sign of the crack opening). A
            global field carries a non-singular part (plate bending, closing stress) that is
            large against a small or negative crack-tip field; J is quadratic in it and its
            outer domain spread 9 % on a closed crack of the dipper, the interaction
            integral 0.4 % (docs/fracture-fem.md).

    Returns:
        :class:`CrackFrontResult` (K_I [Pa·sqrt(m)] at ``phi``; ``k_deepest`` at pi/2).

    The global plate must extend over the mirrored block (the site at least W, L from edges).
    """
    from ..stress.solve_static import StaticModel

    t, a, c = float(t), float(a), float(c)
    for nm, v in (("t", t), ("a", a), ("c", c)):
        if not (np.isfinite(v) and v > 0):
            raise CrackError(f"fem_submodel_crack: {nm} must be > 0, got {v!r}")
    if a >= 0.9 * t:
        raise CrackError(f"fem_submodel_crack: a/t = {a / t:.3g} too deep (< 0.9)")
    T0 = time.perf_counter()
    R = _frame(e_length, e_depth)
    o = np.asarray(origin, float).reshape(3)
    Wb = float(W or submodel_half_extent(c, t))
    Lb = float(L or submodel_half_extent(c, t))
    if c >= 0.8 * Wb:
        raise CrackError(f"fem_submodel_crack: c/W = {c / Wb:.3g} too wide (< 0.8)")
    h = float(front_size or min(a, c) / 12)
    radii = _default_radii(h, n_domains)
    if radii.max() > 0.9 * min(t - a, a, c):
        raise CrackError("fem_submodel_crack: domain radius does not fit; use a smaller front_size")
    far = float(far_size or min(t, c + t) / 3)
    mesh = plate_crack_mesh(t, Wb, Lb, a, c, h, far_size=far, tube_radius=1.05 * radii.max(),
                            pin=False, half=half)
    tm = time.perf_counter() - T0
    t1 = time.perf_counter()
    if solver == "auto":
        solver = "direct" if _estimate_dofs(mesh, order) <= DIRECT_DOFS else "amg"
    if half:
        fixed = {"ligament": "y", "side": "xyz", "side_neg": "xyz", "load": "xyz"}
    else:
        fixed = {"sym_x": "x", "ligament": "y", "side": "xyz", "load": "xyz"}
    model = StaticModel(mesh, E, nu, fixed, order=order, solver=solver)
    x = model.dof_coords
    tol = 1e-7 * max(Wb, Lb, t)
    bnd = np.nonzero((np.abs(x[:, 0]) > Wb - tol) | (x[:, 1] > Lb - tol))[0]
    pb = x[bnd]
    usum = np.zeros((len(bnd), 3))
    mirrors = [(1.0, 1.0), (1.0, -1.0)] if half else [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
    for sx, sy in mirrors:
        m = np.array([sx, sy, 1.0])
        pg = o + (pb * m) @ R.T
        ug = np.asarray(displacement(pg), float).reshape(len(bnd), 3)
        if not np.all(np.isfinite(ug)):
            raise CrackError("fem_submodel_crack: the global displacement is not finite at "
                             "some submodel boundary points (block outside the global body?)")
        usum += (ug @ R) * m
    usym = usum / len(mirrors)
    rigid = None
    if remove_rigid:
        usym, rigid = _remove_rigid_motion(pb, usym, half)
    ub = np.zeros((model.n_nod, 3))
    ub[bnd] = usym
    ub = ub.ravel()
    dofs = model.solve_dofs(-(model.K @ ub)) + ub
    t2 = time.perf_counter()
    front = EllipseFront(a, c, half=half)
    if phi is None:
        deg = [5, 10, 15, 22.5, 30, 45, 60, 75, 90]
        if half:
            deg = deg + [180 - d for d in deg[::-1][1:]]
        phi = np.deg2rad(deg)
    phi = np.unique(np.r_[np.asarray(phi, float).ravel(), np.pi / 2])
    if np.any(phi < 0) or np.any(phi > front.theta_max + 1e-12):
        raise ParameterError(f"fem_submodel_crack: phi must lie in [0, {front.theta_max:.4g}]")
    J, K, info = _front_k(model, dofs, front, h, radii, phi, E, nu, integral=integral)
    tj = time.perf_counter() - t2
    Km = K.mean(0)
    timings = {"mesh": tm, "assemble_solve": t2 - t1, "j_integral": tj,
               "total": time.perf_counter() - T0}
    geom = {"t": t, "W": Wb, "L": Lb, "a": a, "c": c, "origin": o, "frame": R, "E": E,
            "nu": nu, "far_size": far, "half": bool(half), "rigid_removed": rigid, **info}
    i_deep = int(np.argmin(np.abs(phi - np.pi / 2)))
    return CrackFrontResult(
        phi=phi, K_I=Km, K_I_per_domain=K, J=J, radii=radii, domain_spread=_spread(K),
        k_deepest=float(Km[i_deep]), n_dofs=int(model.n_dof), n_cells=int(model.n_cells),
        front_size=h, geometry=geom, timings=timings,
    )


# ------------------------------------------------------------------------------ 2-D cracks
def _fem_2d(kind, a, W, H, sigma, E, nu, tip_size, n_domains, order, solver, ref, integral):
    T0 = time.perf_counter()
    a, W = float(a), float(W)
    if not (0 < a < W):
        raise CrackError(f"fem_{kind}_crack: need 0 < a < W, got a={a}, W={W}")
    H = float(H or 3 * W)
    h = float(tip_size or a / 100)
    radii = _default_radii(h, n_domains)
    if radii.max() > 0.9 * min(a, W - a):
        raise CrackError(f"fem_{kind}_crack: domain radius {radii.max():.3g} does not fit; refine")
    dz = 2 * h
    mesh = slab_crack_mesh(kind, a, W, H, h, dz=dz, tube_radius=1.05 * radii.max())
    tm = time.perf_counter() - T0
    # u_z = 0 on both faces: plane strain. The edge-crack strip has no x symmetry plane: its
    # x translation is removed on the small ``pin`` patch (last ligament segment at x = W).
    fixed = {"ligament": "y", "zfaces": "z", ("sym_x" if kind == "center" else "pin"): "x"}
    from ..stress.solve_static import StaticModel

    t1 = time.perf_counter()
    model = StaticModel(mesh, E, nu, fixed, order=order, solver=solver)
    F = model.load_vector({"load": (0.0, float(sigma), 0.0)})
    dofs = model.solve_dofs(F)
    t2 = time.perf_counter()
    front = LineFront(a, dz)
    vals = _edi(model, dofs, front, None, radii, 2.0, integral)[0]
    if integral == "interaction":
        K = vals[:, 0]
        J = (K * K * (1 - nu * nu) / E)[:, None]
    else:
        J = vals
        K = _k_from_j(J, E, nu)[:, 0]
    tj = time.perf_counter() - t2
    K_ref = float(ref(a / W) * sigma * math.sqrt(math.pi * a))
    return Crack2DResult(
        K_I=float(K.mean()), K_I_per_domain=K, J=J[:, 0], radii=radii, domain_spread=_spread(K[:, None]),
        K_ref=K_ref, n_dofs=int(model.n_dof), n_cells=int(model.n_cells), tip_size=h,
        timings={"mesh": tm, "assemble_solve": t2 - t1, "j_integral": tj,
                 "total": time.perf_counter() - T0},
    )


def fem_edge_crack(a: float, W: float, sigma: float = 100e6, E: float = 230e9, nu: float = 0.3,
                   tip_size: float | None = None, n_domains: int = 3, order: int = 2, *,
                   H: float | None = None, solver: str = "auto",
                   integral: str = "J") -> Crack2DResult:
    """Single edge crack of depth ``a`` in a strip of width ``W`` (plane strain), remote tension
    ``sigma`` on the ends y = ±H (default H = 3 W); reference :func:`tada_edge_crack_f`."""
    return _fem_2d("edge", a, W, H, sigma, E, nu, tip_size, n_domains, order, solver,
                   tada_edge_crack_f, integral)


def fem_center_crack(a: float, W: float, sigma: float = 100e6, E: float = 230e9, nu: float = 0.3,
                     tip_size: float | None = None, n_domains: int = 3, order: int = 2, *,
                     H: float | None = None, solver: str = "auto",
                     integral: str = "J") -> Crack2DResult:
    """Centre crack 2a in a strip of width 2W (plane strain), remote tension on y = ±H
    (default H = 3 W); reference :func:`tada_center_crack_f`."""
    return _fem_2d("center", a, W, H, sigma, E, nu, tip_size, n_domains, order, solver,
                   tada_center_crack_f, integral)


# ------------------------------------------------------------------------------ SIF source
def fem_delta_k(crack, *, stress=None, aspect: float | None = None, points: str = "max",
                sizes=None, front_size_ratio: float = 1 / 10, max_a_t: float = 0.8,
                route: str = "sfepy", **fem_options):
    """SIF-source factory ``"fem"``: ΔK(c) [MPa·sqrt(m)] of ``crack`` from FEM solves.

    FEM is far too slow to call at every size the life integral asks for, so ΔK is computed at
    ``sizes`` (default 5 sizes of c, log-spaced from 20 % of the crack's own c to the
    Newman-Raju size limit) and interpolated in log-log (linear extrapolation outside).
    The membrane/bending stress ranges come from ``stress`` (default
    :func:`~dipperdyn.fracture.sif.default_site_stress`), as for ``"newman-raju"``.
    ``points``: "max" (larger of the deepest point and the shallowest station, 5 degrees),
    "deepest" or "surface". The model plate half-width is capped at ``max(5 c, 3 t)`` (the
    Newman-Raju width factor of that cap is below 1.01). ``front_size_ratio``: front element
    size / min(a, c, t - a). ``route``: "sfepy" (:func:`fem_surface_crack`) or
    "quarter-point" (:func:`~dipperdyn.fracture.fem_qp.fem_surface_crack_qp`, scikit-fem,
    singular elements: about 1 % higher and converged at the default front size, twice the
    time; the ``"fem-qp"`` source). Extra options go to the route's function.
    """
    from .sif import _max_valid_c, check_points, default_site_stress, growth_aspect

    st = default_site_stress(crack) if stress is None else stress
    k = growth_aspect(crack, aspect)
    t, b = crack.thickness, crack.b
    check_points(points)
    if route == "sfepy":
        solve = fem_surface_crack
    elif route == "quarter-point":
        from .fem_qp import fem_surface_crack_qp as solve
    else:
        raise ParameterError(f"fem_delta_k: route must be 'sfepy' or 'quarter-point', got {route!r}")
    cmax = _max_valid_c(k, t, b, max_a_t)
    cmax = min(cmax, 0.85 * t / k, 0.75 * b)
    sizes = series_sizes(crack.c, cmax, sizes)
    vals = []
    for cc in sizes:
        aa = k * cc
        h = series_front_size(aa, cc, t, front_size_ratio, fem_options)
        bm = min(b, max(5 * cc, 3 * t))  # model width cap: Newman-Raju f_w < 1.01 at c/b = 0.2
        res = solve(t, bm, aa, cc, sigma_t=st.membrane, sigma_b=st.bending, front_size=h,
                    **fem_options)
        vals.append(pick_point(points, res.k_deepest, float(res.K_I[0])) / 1e6)
    return loglog_delta_k(sizes, vals, cmax)


def series_sizes(c, cmax: float, sizes=None) -> np.ndarray:
    """Crack sizes [m] at which the FEM SIF sources solve: ``sizes`` sorted, or by default 5
    sizes log-spaced from ``min(0.2 c, 0.5 cmax)`` to ``cmax``."""
    if sizes is None:
        sizes = np.geomspace(min(0.2 * c, 0.5 * cmax), cmax, 5)
    return np.sort(np.asarray(sizes, float))


def series_front_size(a: float, c: float, t: float, ratio: float, options: dict) -> float:
    """Front element size [m] of an FEM SIF-source solve: ``ratio * min(a, c, t - a)``, smaller
    if needed so that the outer domain radius fits (``n_domains`` from ``options``)."""
    nd = int(options.get("n_domains", 3))
    return min(a, c, t - a) * min(ratio, 0.85 / (2 + 2 * nd))


def pick_point(points: str, k_deepest: float, k_surface: float) -> float:
    """The SIF-source value of ``points``: "max" (the larger), "deepest" or "surface"."""
    return {"max": max(k_deepest, k_surface), "deepest": k_deepest, "surface": k_surface}[points]


def loglog_delta_k(sizes, values, max_size: float):
    """ΔK(c) callable [MPa·sqrt(m)] interpolating ``values`` at crack sizes ``sizes`` [m] in
    log-log (linear extrapolation outside; one size: ΔK ∝ sqrt(c)). The FEM SIF sources
    solve at a few sizes and hand this to the life integral. Attributes ``max_size`` [m],
    ``sizes`` and ``values``."""
    sizes = np.asarray(sizes, float)
    vals = np.asarray(values, float)
    if np.any(vals <= 0):
        raise CrackError(f"ΔK must be > 0 at every size to interpolate in log-log, got {vals.tolist()} "
                         "MPa·sqrt(m) (a crack that never opens does not grow)")
    lx, ly = np.log(sizes), np.log(vals)

    def delta_k(c):
        c = np.asarray(c, dtype=float)
        x = np.log(c)
        if len(lx) == 1:
            return np.exp(ly[0] + 0.5 * (x - lx[0]))
        y = np.interp(x, lx, ly)
        lo, hi = x < lx[0], x > lx[-1]
        y = np.where(lo, ly[0] + (x - lx[0]) * (ly[1] - ly[0]) / (lx[1] - lx[0]), y)
        y = np.where(hi, ly[-1] + (x - lx[-1]) * (ly[-1] - ly[-2]) / (lx[-1] - lx[-2]), y)
        return np.exp(y)

    delta_k.max_size = float(max_size)
    delta_k.sizes = sizes
    delta_k.values = vals
    return delta_k


def _register() -> None:
    from .sif import register_sif_source

    register_sif_source("fem", fem_delta_k, replace=True,
                        description="finite-element J-integral route (gmsh + SfePy, EDI)")


_register()
