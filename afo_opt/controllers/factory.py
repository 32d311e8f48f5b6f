"""Build a stance controller by name from a scenario: the registry every command uses.

``make_controller(kind, model, scenario, reference=None)`` with ``kind`` one of
:func:`controller_kinds`. Each entry of :data:`REGISTRY` is a builder
``(model, scenario, reference) -> Controller``; adding a controller is a
two-line edit (a builder function and its registry line). Unknown kinds are a
:class:`ValueError` naming the valid ones.

The default reference is the paper's: constant leg length ``model.lm_ref_m``
and forward speed ``stance.speed_mps`` (:class:`ConstantSpeedReference`).

Controllers count their ``stats()`` over their lifetime; ``reset`` (called at
every stance of a walk) does not clear them.
"""

from __future__ import annotations

from typing import Callable

from ..model import LegModel
from .base import ConstantSpeedReference, Controller, Reference

__all__ = ["REGISTRY", "make_controller", "controller_kinds", "default_reference"]


def default_reference(model: LegModel, scenario) -> Reference:
    """The paper's reference: ``lm_ref`` of the model and the scenario's forward speed."""
    return ConstantSpeedReference(lm_ref_m=model.params.lm_ref_m, v_ly_ref_mps=scenario.stance.speed_mps)


def _pd(model: LegModel, scenario, reference: Reference) -> Controller:
    from .pd import LegPDController

    return LegPDController(model, reference, omega_radps=scenario.stance.omega_radps)


def _passive(model: LegModel, scenario, reference: Reference) -> Controller:
    from .passive import PassiveSpringController

    c = scenario.controller
    return PassiveSpringController(
        model, reference, K_fix_Nmprad=c.K_fix_Nmprad, theta12_0_rad=c.theta12_0_rad,
        omega_radps=scenario.stance.omega_radps, Kd_min_Nspm=c.passive_Kd_min_Nspm,
        Kd_max_Nspm=c.passive_Kd_max_Nspm, guard=c.passive_guard,
    )


def _cartesian(model: LegModel, scenario, reference: Reference) -> Controller:
    from .cartesian import CartesianPDController

    return CartesianPDController(
        model, reference, omega_radps=scenario.stance.omega_radps,
        velocity_reference=scenario.controller.cartesian_velocity_reference,
    )


def _qp(model: LegModel, scenario, reference: Reference, passive: bool = False) -> Controller:
    from .qp import controller_from_scenario

    return controller_from_scenario(model, scenario, reference, passive=passive)


#: kind -> builder(model, scenario, reference). Add an entry to add a controller.
REGISTRY: dict[str, Callable[[LegModel, object, Reference], Controller]] = {
    "pd": _pd,
    "passive": _passive,
    "cartesian": _cartesian,
    "qp": _qp,
    "qp-passive": lambda model, scenario, reference: _qp(model, scenario, reference, passive=True),
}


def controller_kinds() -> list[str]:
    """The names :func:`make_controller` accepts."""
    return list(REGISTRY)


def make_controller(kind: str, model: LegModel, scenario, reference: Reference | None = None) -> Controller:
    """A fresh controller of ``kind`` for ``model`` with the scenario's gains and options.

    Args:
        kind: One of :func:`controller_kinds` (``"pd"``, ``"passive"``, ``"cartesian"``, ...).
        model: The leg.
        scenario: A :class:`afo_opt.problem_file.Scenario` (stance and controller sections are read).
        reference: What to track; default :func:`default_reference`.

    Raises:
        ValueError: unknown ``kind`` (the message lists the valid kinds) or invalid options.
    """
    try:
        builder = REGISTRY[kind]
    except KeyError:
        raise ValueError(f"unknown controller kind {kind!r}; valid kinds: {', '.join(REGISTRY)}") from None
    return builder(model, scenario, reference if reference is not None else default_reference(model, scenario))
