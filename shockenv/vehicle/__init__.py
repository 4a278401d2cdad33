"""The quarter car that carries the damper: parameters and the coupled state equations."""

from .params import BumpStopParams, VehicleParams

__all__ = ["BumpStopParams", "VehicleParams"]
