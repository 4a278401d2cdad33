"""Gymnasium environments: MonoShock-v0 (single car) and its batched vector form."""

from .config import ActionConfig, EnvConfig, ObservationConfig, RandomisationConfig, RewardConfig, RoadConfig
from .scenario import Scenario
from .monoshock import MonoShockEnv, make_config

__all__ = ["ActionConfig", "EnvConfig", "MonoShockEnv", "ObservationConfig", "RandomisationConfig", "RewardConfig",
           "RoadConfig", "Scenario", "make_config"]
