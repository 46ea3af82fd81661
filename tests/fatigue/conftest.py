"""Small seeded duties for the fatigue tests: two sites under wiggly digs of three materials."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from dipperdyn.fatigue.duty import Variant
from dipperdyn.fatigue.histories import DutyHistories, SiteHistory
from dipperdyn.fracture.crack import crack_preset

T = np.linspace(0.0, 1.0, 61)
SHAPE = np.sin(np.pi * T) ** 2  # 0 -> 1 -> 0: one load cycle per dig
PHASE = np.where(T < 0.5, 0, 3).astype(np.int8)
MATERIALS = ["base", "coal", "granite"]


def site_history(mem_peaks, ben_ratio=0.25, wiggle=0.0, detail="IIW:FAT90", crack="V"):
    """A site's membrane and bending history per variant [Pa]: ``mem_peaks`` times the dig's
    shape (plus a wiggle), bending ``ben_ratio`` of it."""
    cr = crack_preset(crack)
    shape = SHAPE + wiggle * np.sin(9 * np.pi * T) * SHAPE
    mem = tuple(p * shape for p in mem_peaks)
    ben = tuple(ben_ratio * p * shape for p in mem_peaks)
    return SiteHistory(cr.name, mem, ben, cr.thickness, detail, cr)


def duty_histories(sites, materials=MATERIALS, reference=None):
    """DutyHistories of ``sites`` under one variant per material (equal weights)."""
    vs = tuple(Variant(m, 10.0, 1.0, 1.0, 1.0 / len(materials)) for m in materials)
    return DutyHistories(vs, tuple(PHASE for _ in vs), tuple(sites), reference or {})


def two_sites(detail="IIW:FAT90"):
    """Two sites with wiggly digs of three materials (one with a compressive dig)."""
    return [site_history([100e6, 140e6, 180e6], wiggle=0.3, detail=detail, crack="V"),
            site_history([80e6, -30e6, 150e6], wiggle=0.2, detail=detail, crack="III")]


def sequence(seed=2, n=3000, n_var=3):
    """A seeded cycle sequence: the variant index of each of ``n`` duty cycles."""
    return np.random.default_rng(seed).integers(0, n_var, n)


@pytest.fixture
def duties():
    """The helpers above: ``site_history``, ``duty_histories``, ``two_sites``, ``sequence``."""
    return SimpleNamespace(site_history=site_history, duty_histories=duty_histories,
                           two_sites=two_sites, sequence=sequence, T=T, PHASE=PHASE)
