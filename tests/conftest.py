"""Shared fixtures: the paper's leg and seeded random states away from singular postures."""

from __future__ import annotations

import numpy as np
import pytest

from afo_opt.model import LegModel
from afo_opt.params import LegParameters


@pytest.fixture(scope="session")
def paper_params() -> LegParameters:
    return LegParameters()


@pytest.fixture(scope="session")
def paper_model(paper_params) -> LegModel:
    return LegModel.from_params(paper_params)


def random_states(n: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """Seeded random states ``(q, v)`` with the knee bent (``theta2`` in [0.1, 2.5] rad)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = np.array([rng.uniform(0.5, 2.6), rng.uniform(0.1, 2.5)])
        v = rng.uniform(-4.0, 4.0, size=2)
        out.append((q, v))
    return out
