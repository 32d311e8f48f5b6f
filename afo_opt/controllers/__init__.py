"""Stance controllers: each maps the leg's state to the actuator torques ``(tau1, tau12)``."""

from .base import Command, Controller, ConstantSpeedReference, Reference, ReferenceSample, saturate

__all__ = ["Command", "Controller", "ConstantSpeedReference", "Reference", "ReferenceSample", "saturate"]
