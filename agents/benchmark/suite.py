"""Suites: named, seeded lists of :class:`shockenv.scenario.Scenario` with a split each.

Shipped suites live in ``configs/benchmark/`` (``quick``, the default; ``full``, the paper-grade
one; ``ci``; ``v1``, the suite of the first benchmark; ``heldout_cars``, cars and dampers that pin
their ``Scenario.car``, and ``heldout_roads``, its roads with the configured car), written by
``scripts/make_suites.py``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from shockenv.config import ConfigError, from_mapping, load_yaml_file
from shockenv.resources import config_dir
from shockenv.scenario import SPLITS, Scenario

SUITE_DIR = config_dir("benchmark")
#: the suite of ``shockenv benchmark`` without ``--suite``
DEFAULT_SUITE = "quick"
#: duration of a suite scenario that does not give its own [s]
DEFAULT_DURATION_S = 10.0


@dataclass(frozen=True)
class Suite:
    """A named list of benchmark scenarios with unique names."""

    name: str
    scenarios: tuple[Scenario, ...]
    description: str = ""

    def __post_init__(self) -> None:
        if not self.scenarios:
            raise ValueError(f"suite {self.name!r}: scenarios must not be empty")
        fixed = []
        for sc in self.scenarios:
            if not isinstance(sc, Scenario):
                raise TypeError(f"suite {self.name!r}: expected Scenario items, got {type(sc).__name__}")
            if sc.duration_s is None:
                sc = dataclasses.replace(sc, duration_s=DEFAULT_DURATION_S)
            fixed.append(sc.require(fixed=True, split=True, named=True, duration=True))
        object.__setattr__(self, "scenarios", tuple(fixed))
        names = [s.name for s in self.scenarios]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"suite {self.name!r}: duplicate scenario name(s) {dupes}")

    def select(self, split: str = "all") -> Suite:
        """The scenarios of one split (``tuning``, ``validation``, ``test``) or all of them (``all``)."""
        if split == "all":
            return self
        if split not in SPLITS:
            raise ValueError(f"split = {split!r}: must be 'all' or one of {SPLITS}")
        chosen = tuple(s for s in self.scenarios if s.split == split)
        if not chosen:
            raise ValueError(f"suite {self.name!r} has no {split!r} scenario")
        return dataclasses.replace(self, scenarios=chosen)

    @property
    def splits(self) -> tuple[str, ...]:
        """The splits the suite has, in :data:`SPLITS` order."""
        return tuple(sp for sp in SPLITS if any(s.split == sp for s in self.scenarios))

    @property
    def max_duration_s(self) -> float:
        return max(s.duration_s for s in self.scenarios)

    def road_seeds(self) -> dict[str, set[int]]:
        """Split -> the ISO 8608 road seeds its scenarios drive on."""
        out: dict[str, set[int]] = {sp: set() for sp in self.splits}
        for s in self.scenarios:
            if s.kind == "iso8608" and s.road_seed is not None:
                out[s.split].add(int(s.road_seed))
        return out

    def __getitem__(self, name: str) -> Scenario:
        for s in self.scenarios:
            if s.name == name:
                return s
        raise KeyError(name)


def load_suite(spec: str | Path | Suite | Mapping) -> Suite:
    """A suite from a name in ``configs/benchmark/`` (``quick``, ``full``, ``ci``, ``v1``,
    ``heldout_cars``, ``heldout_roads``), a YAML path or a mapping.

    Raises :class:`shockenv.config.ConfigError` (naming the file and key) on a missing file,
    an unknown or missing key, a wrong type or an invalid scenario.
    """
    if isinstance(spec, Suite):
        return spec
    if isinstance(spec, Mapping):
        _no_profiles(spec)
        return from_mapping(Suite, spec)
    path = Path(spec)
    if not path.suffix and not path.exists():
        path = SUITE_DIR / f"{spec}.yaml"
        if not path.is_file():
            known = sorted(p.stem for p in SUITE_DIR.glob("*.yaml"))
            raise ConfigError(f"no benchmark suite {str(spec)!r}: not a file and not one of {known}")
    if not path.is_file():
        raise ConfigError(f"{path}: no such suite file")
    data = load_yaml_file(path)
    try:
        _no_profiles(data)
        return from_mapping(Suite, data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _no_profiles(data: Any) -> None:
    """A suite file describes its roads; a ``profile`` (a RoadProfile object) cannot be written in one."""
    items = data.get("scenarios") if isinstance(data, Mapping) else None
    for i, item in enumerate(items if isinstance(items, (list, tuple)) else ()):
        if isinstance(item, Mapping) and item.get("profile") is not None:
            raise ConfigError(f"scenarios[{i}].profile: a road profile cannot be given in a suite file "
                              f"(describe the road with kind and its parameters)")
