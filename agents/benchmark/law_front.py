"""A classic law's own front: the law run at a grid of its gains, as the passive front is run at a
grid of fixed settings.

A controller that reads what a law reads (a preview policy and the preview law, say) is best
judged against that law *at equal tyre load*. One tuned setting of the law sits at one tyre load;
comparing both with the passive front (:mod:`.front`) puts each on its own stretch of that
front, and where the front is steep (near its firm end, where the preview controllers ride) the
difference of the two gains carries the front's slope and its uncertainty. The law's front
removes that step: its settings span a range of tyre loads, and a controller's a_w gain against it
is ``x_L(y_c) - x_c``, ``x_L`` the law's non-dominated settings interpolated at the controller's
tyre load (the same plane, normalisation, interpolation, clamping and paired bootstrap as the
passive front: :func:`.front.front_gains` on a :class:`.front.Plane` of the law's settings).

**Settings.** Each gain of the grid (:data:`LAW_FRONT_GRIDS`) takes each of its levels, every
combination once: a factor of its tuned value (``scales``), or a value (``values``: gains such as
a firmness bound, whose tuned value may be 0); the other gains stay as tuned
(``configs/agents/<law>.yaml``). With factor 1 on every scaled gain and the tuned value among
every valued gain's levels, the tuned law is one of the settings, and the law's front is at least
as good as the tuned law at every tyre load the grid spans. The default grids are chosen on the
tuning split (see :data:`LAW_FRONT_GRIDS`); the front is then the envelope on the reported split
itself, which favours the law (as the passive front favours the passive damper).

Outside the grid's range of tyre loads the end point is used (``clamped``), which understates a
gain, as on the passive front.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: per law, the default grid: ``scales`` (gain -> factors of its tuned value) and ``values`` (gain ->
#: values). Each was chosen on the tuning split, on one road per ISO class and speed (12 roads):
#:
#: * skyhook_preview, from a 5 x 6 grid (c_sky x 0.25 .. 4, c_ff x 0 .. 3): its front ran from 94 %
#:   to 127 % tyre load; c_sky x 4 was on it only as its last point (94 %, a_w 82 %), far from any
#:   controller, and is left out; c_ff x 1.25 is added where the learned preview policies ride
#:   (97 % to 100 %);
#: * mixed_sh_add, from alpha_s x 0.5 / 1 / 2, max_firmness 0.4 .. 1 and min_firmness 0 / 0.1 / 0.2
#:   (45 settings): its front ran from 107 % to 123 % tyre load, min_firmness moving along it;
#:   max_firmness 1 was never on it and is left out; min_firmness 0.3 is added to reach below the
#:   learned policies without preview (110 % to 112 % on test).
LAW_FRONT_GRIDS: dict[str, dict[str, dict[str, tuple[float, ...]]]] = {
    "skyhook_preview": {"scales": {"c_sky_nspm": (0.25, 0.5, 1.0, 2.0),
                                   "c_ff_nspm": (0.0, 0.5, 1.0, 1.25, 1.5, 2.0, 3.0)}},
    "mixed_sh_add": {"scales": {"alpha_s": (0.5, 1.0, 2.0)},
                     "values": {"max_firmness": (0.4, 0.5, 0.6, 0.8), "min_firmness": (0.0, 0.1, 0.2, 0.3)}},
}


@dataclass(frozen=True)
class LawFrontSpec:
    """The law ``law`` (a controller name with tuned gains) at every combination of ``scales``
    (gain name -> factors of its tuned value) and ``values`` (gain name -> values, for gains such
    as a firmness bound, whose tuned value may be 0); both empty: :data:`LAW_FRONT_GRIDS`."""

    law: str
    scales: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    values: Mapping[str, tuple[float, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.scales and not self.values:
            if self.law not in LAW_FRONT_GRIDS:
                raise ValueError(f"law front {self.law!r}: no default grid of gains; laws with one: "
                                 f"{sorted(LAW_FRONT_GRIDS)} (or give scales or values)")
            grid = LAW_FRONT_GRIDS[self.law]
            object.__setattr__(self, "scales", dict(grid.get("scales", {})))
            object.__setattr__(self, "values", dict(grid.get("values", {})))
        for kind in ("scales", "values"):
            for gain, levels in getattr(self, kind).items():
                if not (isinstance(levels, (tuple, list)) and len(levels) >= 1
                        and all(isinstance(f, (int, float)) and not isinstance(f, bool) and math.isfinite(f)
                                and f >= 0 for f in levels) and len(set(levels)) == len(levels)):
                    raise ValueError(f"law front {self.law!r}: {kind}[{gain!r}] = {levels!r}: must be distinct "
                                     f"finite numbers >= 0")
            object.__setattr__(self, kind, {g: tuple(float(f) for f in fs) for g, fs in getattr(self, kind).items()})
        both = sorted(set(self.scales) & set(self.values))
        if both:
            raise ValueError(f"law front {self.law!r}: {both} given both as scales and as values")

    def settings(self, agents_dir: str | Path | None = None) -> dict[str, tuple[Any, dict[str, Any]]]:
        """name -> (controller, description) of every setting of the grid."""
        from ..controllers import make_controller

        tuned = make_controller(self.law, agents_dir=agents_dir)
        known = {f.name for f in dataclasses.fields(tuned) if f.init}
        unknown = sorted((set(self.scales) | set(self.values)) - known)
        if unknown:
            raise ValueError(f"law front {self.law!r}: {unknown} are not gains of {type(tuned).__name__}")
        grid = {**self.scales, **self.values}  # disjoint (checked above)
        out: dict[str, tuple[Any, dict[str, Any]]] = {}
        for combo in itertools.product(*grid.values()):
            level = dict(zip(grid, combo))
            name = self.law + "".join(f".{g}{'x' if g in self.scales else ''}{v:g}" for g, v in level.items())
            gains = {g: v * getattr(tuned, g) if g in self.scales else v for g, v in level.items()}
            off = {g: v for g, v in gains.items() if g.endswith("firmness") and not 0.0 <= v <= 1.0}
            if off:
                raise ValueError(f"law front {self.law!r}: setting {name!r}: {off} must be firmness values in [0, 1]")
            try:
                ctrl = dataclasses.replace(tuned, name=name, **gains)
            except ValueError as exc:
                raise ValueError(f"law front {self.law!r}: setting {name!r}: {exc}") from None
            out[name] = (ctrl, {"kind": "law", "law": self.law,
                                "factors": {g: v for g, v in level.items() if g in self.scales},
                                "values": {g: v for g, v in level.items() if g in self.values}, "gains": gains})
        return out


def law_front_specs(laws: Sequence[str | LawFrontSpec] | None) -> list[LawFrontSpec]:
    """Names or specs -> specs (each law once)."""
    specs = [law if isinstance(law, LawFrontSpec) else LawFrontSpec(law) for law in (laws or ())]
    seen = [s.law for s in specs]
    twice = sorted({n for n in seen if seen.count(n) > 1})
    if twice:
        raise ValueError(f"law fronts {twice} given twice")
    return specs


__all__ = ["LAW_FRONT_GRIDS", "LawFrontSpec", "law_front_specs"]
