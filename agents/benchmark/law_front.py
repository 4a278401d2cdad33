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

**Settings.** Each gain named in :data:`LAW_FRONT_SCALES` is multiplied by each of its factors,
every combination once; the other gains stay as tuned (``configs/agents/<law>.yaml``). Factor 1
on every gain is the tuned law itself, so the law's front is at least as good as the tuned law
at every tyre load the grid spans. The grid is chosen on the tuning split (see
:data:`LAW_FRONT_SCALES`); the front is then the envelope on the reported split itself, which
favours the law (as the passive front favours the passive damper).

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

#: per law, the gains swept and the factors applied to their tuned values. skyhook_preview's grid was
#: chosen on the tuning split (one road per ISO class and speed, 12 roads) from a 5 x 6 grid
#: (c_sky x 0.25 .. 4, c_ff x 0 .. 3): its front ran from 94 % to 127 % tyre load; c_sky x 4 was on
#: it only as its last point (94 % tyre load, a_w 82 %), far from any controller, and is left out;
#: c_ff x 1.25 is added where the learned preview policies ride (97 % to 100 %).
LAW_FRONT_SCALES: dict[str, dict[str, tuple[float, ...]]] = {
    "skyhook_preview": {"c_sky_nspm": (0.25, 0.5, 1.0, 2.0), "c_ff_nspm": (0.0, 0.5, 1.0, 1.25, 1.5, 2.0, 3.0)},
}


@dataclass(frozen=True)
class LawFrontSpec:
    """The law ``law`` (a controller name with tuned gains) at every combination of ``scales``
    (gain name -> factors of its tuned value); ``scales`` empty: :data:`LAW_FRONT_SCALES`."""

    law: str
    scales: Mapping[str, tuple[float, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.scales:
            if self.law not in LAW_FRONT_SCALES:
                raise ValueError(f"law front {self.law!r}: no default grid of gains; laws with one: "
                                 f"{sorted(LAW_FRONT_SCALES)} (or give scales)")
            object.__setattr__(self, "scales", LAW_FRONT_SCALES[self.law])
        for gain, factors in self.scales.items():
            if not (isinstance(factors, (tuple, list)) and len(factors) >= 1
                    and all(isinstance(f, (int, float)) and not isinstance(f, bool) and math.isfinite(f) and f >= 0
                            for f in factors) and len(set(factors)) == len(factors)):
                raise ValueError(f"law front {self.law!r}: scales[{gain!r}] = {factors!r}: must be distinct "
                                 f"finite factors >= 0")
        object.__setattr__(self, "scales", {g: tuple(float(f) for f in fs) for g, fs in self.scales.items()})

    def settings(self, agents_dir: str | Path | None = None) -> dict[str, tuple[Any, dict[str, Any]]]:
        """name -> (controller, description) of every setting of the grid."""
        from ..controllers import make_controller

        tuned = make_controller(self.law, agents_dir=agents_dir)
        known = {f.name for f in dataclasses.fields(tuned) if f.init}
        unknown = sorted(set(self.scales) - known)
        if unknown:
            raise ValueError(f"law front {self.law!r}: {unknown} are not gains of {type(tuned).__name__}")
        out: dict[str, tuple[Any, dict[str, Any]]] = {}
        gains = list(self.scales)
        for factors in itertools.product(*(self.scales[g] for g in gains)):
            name = self.law + "".join(f".{g}x{f:g}" for g, f in zip(gains, factors))
            values = {g: f * getattr(tuned, g) for g, f in zip(gains, factors)}
            out[name] = (dataclasses.replace(tuned, name=name, **values),
                         {"kind": "law", "law": self.law, "factors": dict(zip(gains, factors)), "gains": values})
        return out


def law_front_specs(laws: Sequence[str | LawFrontSpec] | None) -> list[LawFrontSpec]:
    """Names or specs -> specs (each law once)."""
    specs = [law if isinstance(law, LawFrontSpec) else LawFrontSpec(law) for law in (laws or ())]
    seen = [s.law for s in specs]
    twice = sorted({n for n in seen if seen.count(n) > 1})
    if twice:
        raise ValueError(f"law fronts {twice} given twice")
    return specs


__all__ = ["LAW_FRONT_SCALES", "LawFrontSpec", "law_front_specs"]
