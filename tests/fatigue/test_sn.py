"""S-N curves and Miner damage against their closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from dipperdyn.fatigue.sn import (FatigueInputError, equivalent_range, mean_stress_factor,
                                  miner_damage, sn_classes, sn_curve)


def test_iiw_fat90_points():
    c = sn_curve("FAT90")
    assert c.cycles(90e6) == pytest.approx(2e6, rel=1e-12)
    sk = 90e6 * (2e6 / 1e7) ** (1 / 3)  # knee at 1e7 on the m = 3 line
    assert c.delta_sigma_knee == pytest.approx(sk, rel=1e-12)
    assert c.cycles(sk) == pytest.approx(1e7, rel=1e-12)
    assert c.cycles(0.5 * sk) == pytest.approx(1e7 * 2.0**5, rel=1e-12)  # IIW 4.3.1: m2 = 5
    assert sn_curve("FAT90", loading="constant").cycles(0.5 * sk) == pytest.approx(1e7 * 2.0**22, rel=1e-12)
    s = np.geomspace(10e6, 300e6, 50)
    assert np.allclose(c.range_at(c.cycles(s)), s, rtol=1e-12)


@pytest.mark.parametrize("cls,m,c2", [("B", 4.0, 1.01e15), ("C", 3.5, 4.23e13), ("D", 3.0, 1.52e12),
                                       ("E", 3.0, 1.04e12), ("F", 3.0, 6.33e11), ("F2", 3.0, 4.31e11),
                                       ("G", 3.0, 2.48e11), ("W", 3.0, 1.58e11)])
def test_bs7608_table_consistent_with_c2(cls, m, c2):
    # BS 7608:1993 Table 8 gives C2 of N S^m = C2 (S in MPa): the tabulated S0 at 1e7 cycles
    # is rounded to 1 MPa, so 1 % tolerance
    c = sn_curve(f"BS7608:{cls}")
    assert c.m1 == m
    assert c.cycles(c.delta_sigma_ref) == pytest.approx(1e7)
    assert 1e7 * (c.delta_sigma_ref / 1e6) ** m == pytest.approx(c2, rel=0.01 * m)


def test_thickness_correction():
    # IIW 2016 3.5.3: (25 / t)^0.3 above 25 mm, none below; BS 7608: (16 / t)^0.25
    assert sn_curve("FAT90", 0.1).delta_sigma_ref == pytest.approx(90e6 * 0.25**0.3, rel=1e-12)
    assert sn_curve("FAT90", 0.02).delta_sigma_ref == pytest.approx(90e6)
    assert sn_curve("BS7608:F", 0.064).delta_sigma_ref == pytest.approx(40e6 * 0.25**0.25, rel=1e-12)


def test_miner_constant_amplitude_closed_form():
    c = sn_curve("FAT71")
    n = 123456.0
    assert miner_damage(c, [150e6], [n]) == pytest.approx(n / (2e6 * (71 / 150) ** 3), rel=1e-12)


def test_miner_two_blocks_closed_form():
    c = sn_curve("FAT80")
    sk = c.delta_sigma_knee
    s1, s2 = 160e6, 0.6 * sk  # one block above, one below the knee
    n1, n2 = 1e4, 3e7
    d = n1 / (2e6 * (80e6 / s1) ** 3) + n2 / (1e7 * (sk / s2) ** 5)
    assert miner_damage(c, [s1, s2], [n1, n2]) == pytest.approx(d, rel=1e-12)
    # the equivalent range applied n1 + n2 times gives the same damage
    eq = equivalent_range(c, [s1, s2], [n1, n2])
    assert miner_damage(c, [eq], [n1 + n2]) == pytest.approx(d, rel=1e-9)


def test_mean_stress_factor_iiw():
    assert mean_stress_factor(0.3) == 1.0
    assert mean_stress_factor([-2.0, 0.0, 0.5, 0.8], "low") == pytest.approx([1.6, 1.2, 1.0, 1.0])
    assert mean_stress_factor([-2.0, -1.0, -0.25, 0.5], "moderate") == pytest.approx([1.3, 1.3, 1.0, 1.0])
    # both formulas are continuous where they meet 1 (R = 0.5 and R = -0.25)
    assert mean_stress_factor([0.5 - 1e-12], "low")[0] == pytest.approx(1.0)


def test_bad_class_and_inputs():
    assert "IIW:FAT90" in sn_classes() and "BS7608:F2" in sn_classes()
    with pytest.raises(FatigueInputError, match="unknown S-N class"):
        sn_curve("FAT7")
    with pytest.raises(FatigueInputError):
        miner_damage(sn_curve("FAT90"), [np.nan], [1.0])
    with pytest.raises(FatigueInputError):
        miner_damage(sn_curve("FAT90"), [1e6], [-1.0])


def _rows():
    import csv
    from importlib import resources

    text = (resources.files("dipperdyn") / "data" / "sn_curves.csv").read_text(encoding="utf-8")
    return list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))


def test_every_row_names_what_it_was_checked_against():
    for r in _rows():
        v = r["verified_against"].strip()
        assert v and (v.startswith("unverified: entered from") or "/" in v), r["detail_class"]


#: BS 7608:1993 Table 8 mean-curve constants as tabulated by the public sources named in the
#: table's ``verified_against`` column (log10 C0, SD of log10 N, m, S0 at 1e7 cycles [MPa]).
BS7608_SOURCE = {"B": (15.3697, 0.1821, 4.0, 100), "C": (14.0342, 0.2041, 3.5, 78),
                 "D": (12.6007, 0.2095, 3.0, 53), "E": (12.5169, 0.2509, 3.0, 47),
                 "F": (12.2370, 0.2183, 3.0, 40), "F2": (12.0900, 0.2279, 3.0, 35),
                 "G": (11.7525, 0.1793, 3.0, 29), "W": (11.5662, 0.1846, 3.0, 25)}


@pytest.mark.parametrize("cls", sorted(BS7608_SOURCE))
def test_bs7608_rows_equal_the_verified_constants(cls):
    lc, sd, m, s0 = BS7608_SOURCE[cls]
    r = next(r for r in _rows() if r["standard"] == "BS7608" and r["detail_class"] == cls)
    assert (float(r["log10_c0_mean"]), float(r["sd_log10_n"]), float(r["m1"]), float(r["delta_sigma_ref_mpa"])) == (lc, sd, m, s0)
    assert float(r["d_sd_below_mean"]) == 2.0 and float(r["m2_variable"]) == m + 2  # Delta m = 2 beyond 1e7
    # the design curve d = 2 SD below the mean passes through S0 at 1e7 cycles; S0 is printed
    # to 1 MPa, so |log10 N(S0) - 7| <= m log10((S0 + 0.5) / S0)
    c = sn_curve(f"BS7608:{cls}")
    log_n = lc - 2 * sd - m * np.log10(s0)
    assert abs(log_n - 7.0) <= m * np.log10((s0 + 0.5) / s0)
    assert c.cycles(s0 * 1e6) == pytest.approx(1e7, rel=1e-12)


def test_hot_spot_weights_are_the_linear_extrapolation():
    # IIW type "a" surface extrapolation: the weights 1.67 / -0.67 (0.4 t, 1.0 t) and
    # 1.5 / -0.5 (0.5 t, 1.5 t) are the straight line through the two read-out points taken to
    # the toe; a linear stress field is reproduced exactly
    from dipperdyn.stress.hotspots import RULES, extrapolate

    assert RULES == {"fine": (0.4, 1.0), "coarse": (0.5, 1.5)}
    assert extrapolate(1.0, 0.0, "fine") == pytest.approx(5 / 3) and round(5 / 3, 2) == 1.67
    assert extrapolate(0.0, 1.0, "fine") == pytest.approx(-2 / 3) and round(-2 / 3, 2) == -0.67
    assert extrapolate(1.0, 0.0, "coarse") == pytest.approx(1.5)
    a, b = 120e6, -40e6  # sigma(x) = a + b x / t
    for rule, (d1, d2) in RULES.items():
        assert extrapolate(a + b * d1, a + b * d2, rule) == pytest.approx(a, rel=1e-14)
