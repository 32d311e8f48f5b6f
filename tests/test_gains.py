"""Pole assignment: stance PD (eq 16) and step-to-step feedback (eq 20)."""

from __future__ import annotations

import numpy as np
import pytest

from afo_opt.gains import pd_gains_from_pole, step_gains_from_poles
from afo_opt.step_to_step import step_matrices


def test_paper_pd_gains():
    g = pd_gains_from_pole(50.0, 50.0)
    assert g.Kp_Npm == pytest.approx(125000.0)
    assert g.Kdx_Nspm == g.Kdy_Nspm == pytest.approx(5000.0)


@pytest.mark.parametrize("omega, mass", [(50.0, 50.0), (10.0, 3.0), (120.0, 80.0)])
def test_closed_loop_has_a_double_pole_at_minus_omega(omega, mass):
    g = pd_gains_from_pole(omega, mass)
    roots = np.roots([mass, g.Kdx_Nspm, g.Kp_Npm])
    np.testing.assert_allclose(roots, [-omega, -omega], rtol=1e-6)


@pytest.mark.parametrize("omega, mass", [(0.0, 50.0), (-1.0, 50.0), (50.0, 0.0), (float("nan"), 1.0)])
def test_bad_pole_or_mass(omega, mass):
    with pytest.raises(ValueError):
        pd_gains_from_pole(omega, mass)


def test_step_gains_place_the_step_map_poles():
    rng = np.random.default_rng(0)
    for _ in range(100):
        lam = np.sort(rng.uniform(-0.9, 0.9, size=2))
        b = rng.uniform(2.0, 5.0)
        T = rng.uniform(0.3, 1.0)
        h = step_gains_from_poles(lam[0], lam[1], b, T)
        A, B = step_matrices(b, T)
        closed = A - np.outer(B, [h.h1, h.h2])
        np.testing.assert_allclose(np.sort(np.linalg.eigvals(closed).real), lam, atol=1e-8)
        ch, sh = np.cosh(b * T), np.sinh(b * T)
        # CONVENTIONS.md: det = 1 - h1 and trace = ch (2 - h1) - b sh h2.
        assert np.linalg.det(closed) == pytest.approx(1 - h.h1)
        assert np.trace(closed) == pytest.approx(ch * (2 - h.h1) - b * sh * h.h2)
