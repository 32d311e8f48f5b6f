"""afo-opt: gait planning, control and passive-spring design for a biarticular ankle-foot orthosis.

The method is the Mono-Bi leg of "Velocity Control for Walk Assistance by
Endeffector Force in the Leg Coordinate based on the Biarticularly-actuated
System"; frames, signs and errata are in ``docs/conventions.md``.
"""

from .params import LegParameters, ParameterError

__version__ = "0.1.0"

__all__ = ["LegParameters", "ParameterError", "__version__"]
