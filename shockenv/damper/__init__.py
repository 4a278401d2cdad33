"""The monotube damper: parameters, state equations (full and reduced), the ``Damper``."""

from .damper import Damper
from .params import (ChamberParams, DamperParams, FloatingPistonParams, FluidParams, GasParams, PistonParams,
                     PortParams, TubeParams, ValveParams)

__all__ = ["ChamberParams", "Damper", "DamperParams", "FloatingPistonParams", "FluidParams", "GasParams",
           "PistonParams", "PortParams", "TubeParams", "ValveParams"]
