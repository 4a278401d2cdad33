"""Damping controllers for MonoShock-v0: one ``Controller`` protocol, one rollout loop.

Passive settings and the classic semi-active laws (skyhook on-off and continuous,
groundhook, hybrid, ADD, Mixed SH-ADD, and skyhook with road preview) read only what a car
measures; force laws go through the damper model's own inverse force map.
"""

from .base import SIGNALS, Controller, Episode, SignalError, rollout, sensors
from .controllers import ADD, CONTROLLERS, Groundhook, Hybrid, MixedSHADD, Passive, Skyhook, SkyhookOnOff, SkyhookPreview
from .estimators import VelocityEstimator
from .inverse import ForceMap, firmness_action, force_map

__all__ = ["ADD", "CONTROLLERS", "SIGNALS", "Controller", "SignalError", "Episode", "ForceMap", "Groundhook", "Hybrid", "MixedSHADD",
           "Passive", "Skyhook", "SkyhookOnOff", "SkyhookPreview", "VelocityEstimator", "firmness_action", "force_map", "rollout",
           "sensors"]
