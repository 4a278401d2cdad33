"""The passive Pareto front: the reference every controller is measured against.

**Settings.** Fixed valve settings, swept (:class:`FrontSpec`): a firmness sweep (both valves
at one firmness, ``firmness_points`` >= 11 from soft to firm) and a grid over the blow-off and
bleed firmness set separately (``grid_points`` x ``grid_points`` >= 5 x 5, :class:`PassiveValves`;
action mode ``both``, the env's default), plus ``passive_nominal``. Grid points on the diagonal
that the sweep already holds are not run twice.

**Plane.** On the ISO 8608 scenarios of a split, each setting ``p`` is the point
``x_p = mean_s 100 a_w(p, s) / a_w(nom, s)``, ``y_p = mean_s 100 F(p, s) / F(nom, s)``
(``a_w`` the Wk-weighted r.m.s. body acceleration, ``F`` the r.m.s. dynamic tyre load, ``nom``
passive_nominal on the same road ``s``): % of the nominal damper, every road weighing the same.
The front is the non-dominated settings (lower is better on both), sorted by ``x``: ``x``
rises and ``y`` falls strictly along it; between neighbours it is interpolated linearly.

**Gains** (points of that plane, + better than the front), for a controller at ``(x_c, y_c)``:

* ``aw_gain`` = ``x_F(y_c) - x_c``: the front's a_w at the controller's tyre load, minus its own;
* ``tyre_gain`` = ``y_F(x_c) - y_c``: the front's tyre load at the controller's a_w, minus its own.

Two controllers are compared by the difference of their a_w gains (``aw_gain_minus``), its
interval from the same resamples of the roads and of the front (paired).

Outside the front's range the end point is used (``clamped``), which understates a gain.
A gain is the mean of per-scenario paired differences: with the compared front point the mix
``(1 - w) p_i + w p_j`` of two neighbours, ``aw_gain = mean_s 100 [(1 - w) a_w(p_i, s) +
w a_w(p_j, s) - a_w(c, s)] / a_w(nom, s)``. Its 95 % interval is a paired bootstrap over the
split's roads that recomputes the front, the compared point and the controller's point on every
resample (so the uncertainty of the front itself is in it; :mod:`.stats`).

**Travel**, the third objective: beside each gain, the controller's peak travel relative to the
compared point's (mean of per-road ratios, %), and the roads on which it reaches the bump stops
where the nearer neighbour of the compared point does not; ``flag`` when the first exceeds
:data:`TRAVEL_FLAG_PCT` or the second is non-zero.

**Cache.** The settings' metrics per road are cached (:class:`FrontCache`) in one JSON file per
environment configuration (damper, vehicle, fidelity, action map, ...; a hash of its mapping and
of the simulation code) under the user's cache directory, keyed by road and setting; never
inside the installed package.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import stats

#: peak travel above the compared passive point's that flags a controller [%]
TRAVEL_FLAG_PCT = 10.0
#: metrics of the plane and of the travel objective (shockenv.metrics.METRICS keys)
X_KEY, Y_KEY, TRAVEL_KEY, BUMP_KEY = "wk_rms_mps2", "tyre_load_rms_rel", "travel_peak_m", "bump_stop_contacts_count"
#: front metric set kept per setting and road
FRONT_KEYS = (X_KEY, Y_KEY, TRAVEL_KEY, BUMP_KEY, "vdv_mps175", "tyre_load_peak_rel")


# --------------------------------------------------------------------------- settings
@dataclass
class PassiveValves:
    """A fixed setting with the blow-off and the bleed valve at their own firmness (0 soft .. 1 firm).

    Needs the action mode ``both`` (one blow-off and one bleed entry per channel); every channel
    gets the same pair."""

    name: str = "passive_valves"
    blow_off: float = 0.5
    bleed: float = 0.5
    signals: typing.ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        for f in ("blow_off", "bleed"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and 0.0 <= v <= 1.0):
                raise ValueError(f"PassiveValves.{f} = {v!r}: must be a firmness in [0, 1]")

    def reset(self, env: Any, dt_s: float) -> None:
        action = env.config.action
        if action.mode != "both":
            raise ValueError(f"PassiveValves needs action mode 'both' (blow-off and bleed entries); the env has "
                             f"action.mode = {action.mode!r}")
        self._action = np.array([2.0 * (self.blow_off if lab.startswith("blow_off") else self.bleed) - 1.0
                                 for lab in action.labels], dtype=np.float32)

    def act(self, obs: Any, info: Any) -> np.ndarray:
        return self._action


@dataclass(frozen=True)
class FrontSpec:
    """Which passive settings make the front (see the module docstring)."""

    firmness_points: int = 11
    grid_points: int = 5

    def __post_init__(self) -> None:
        for f, low in (("firmness_points", 2), ("grid_points", 0)):
            v = getattr(self, f)
            if not (isinstance(v, int) and not isinstance(v, bool) and low <= v <= 101) or v == 1:
                raise ValueError(f"FrontSpec.{f} = {v!r}: must be an integer in [{low}, 101] (not 1)")

    def settings(self, action_mode: str) -> dict[str, tuple[Any, dict[str, Any]]]:
        """name -> (controller, description) of every setting; the grid only in action mode ``both``."""
        from ..controllers import Passive

        out: dict[str, tuple[Any, dict[str, Any]]] = {}
        firm = [round(float(f), 6) for f in np.linspace(0.0, 1.0, self.firmness_points)]
        for f in firm:
            name = f"firmness_{f:.2f}"
            out[name] = (Passive(name=name, firmness=f), {"kind": "firmness", "firmness": f})
        if self.grid_points and action_mode == "both":
            levels = [round(float(v), 6) for v in np.linspace(0.0, 1.0, self.grid_points)]
            for b in levels:
                for bl in levels:
                    if b == bl and b in firm:
                        continue
                    name = f"valves_bo{b:.2f}_bl{bl:.2f}"
                    out[name] = (PassiveValves(name=name, blow_off=b, bleed=bl),
                                 {"kind": "valves", "blow_off": b, "bleed": bl})
        return out


# --------------------------------------------------------------------------- the front
def pareto_front(x: Sequence[float], y: Sequence[float]) -> np.ndarray:
    """Indices of the non-dominated points (minimising both), sorted by ``x``: ``x`` rises and ``y``
    falls strictly along them. Non-finite points are left out; of equal points the first is kept."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    order = ok[np.lexsort((ok, y[ok], x[ok]))]
    keep, best = [], math.inf
    for i in order:
        if y[i] < best:
            keep.append(i)
            best = y[i]
    return np.asarray(keep, dtype=int)


def _segment(value: float, xp: np.ndarray) -> tuple[int, int, float, bool]:
    """(i, j, w, clamped) with ``value ~ (1 - w) xp[i] + w xp[j]`` on increasing ``xp``."""
    if value <= xp[0]:
        return 0, 0, 0.0, value < xp[0]
    if value >= xp[-1]:
        k = xp.size - 1
        return k, k, 0.0, value > xp[-1]
    j = int(np.searchsorted(xp, value, side="right"))
    i = j - 1
    w = (value - xp[i]) / (xp[j] - xp[i])
    return i, j, float(w), False


def interpolate(front_x: np.ndarray, front_y: np.ndarray, *, at_y: float | None = None,
                at_x: float | None = None) -> float:
    """The front's ``x`` at tyre load ``at_y``, or its ``y`` at ``at_x`` (linear; end points outside)."""
    fx, fy = np.asarray(front_x, dtype=float), np.asarray(front_y, dtype=float)
    if (at_x is None) == (at_y is None):
        raise ValueError("interpolate: give exactly one of at_x, at_y")
    if at_y is not None:
        return float(np.interp(at_y, fy[::-1], fx[::-1]))
    return float(np.interp(at_x, fx, fy))


@dataclass
class Plane:
    """The settings' per-road metrics on one group of roads, normalised by passive_nominal (%)."""

    names: list[str]
    scenarios: list[str]
    x: np.ndarray  # (P, S) 100 a_w / a_w(nom)
    y: np.ndarray  # (P, S) 100 F / F(nom)
    travel: np.ndarray  # (P, S) peak travel [m]
    bump: np.ndarray  # (P, S) bump-stop contacts

    @classmethod
    def build(cls, settings: Mapping[str, Mapping[str, Mapping[str, float]]], reference: Mapping[str, Mapping[str, float]],
              scenarios: Sequence[str]) -> Plane:
        names = list(settings)
        ref_x = np.array([reference[s][X_KEY] for s in scenarios])
        ref_y = np.array([reference[s][Y_KEY] for s in scenarios])
        get = lambda k: np.array([[settings[p][s][k] for s in scenarios] for p in names], dtype=float)  # noqa: E731
        return cls(names, list(scenarios), 100.0 * get(X_KEY) / ref_x, 100.0 * get(Y_KEY) / ref_y,
                   get(TRAVEL_KEY), get(BUMP_KEY))

    def normalise(self, per: Mapping[str, Mapping[str, float]], reference: Mapping[str, Mapping[str, float]]):
        """A controller's per-road (x, y, travel, bump) arrays."""
        s = self.scenarios
        x = np.array([100.0 * per[n][X_KEY] / reference[n][X_KEY] for n in s])
        y = np.array([100.0 * per[n][Y_KEY] / reference[n][Y_KEY] for n in s])
        return x, y, np.array([per[n][TRAVEL_KEY] for n in s]), np.array([per[n][BUMP_KEY] for n in s])

    def front(self, idx: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(indices, x, y) of the front on the roads ``idx`` (default all)."""
        xm = self.x.mean(axis=1) if idx is None else self.x[:, idx].mean(axis=1)
        ym = self.y.mean(axis=1) if idx is None else self.y[:, idx].mean(axis=1)
        f = pareto_front(xm, ym)
        return f, xm[f], ym[f]

    def to_dict(self) -> dict[str, Any]:
        f, fx, fy = self.front()
        return {"n_scenarios": len(self.scenarios), "scenarios": self.scenarios,
                "settings": {p: {"aw_pct": float(self.x[i].mean()), "tyre_pct": float(self.y[i].mean()),
                                 "travel_peak_m": float(self.travel[i].mean())} for i, p in enumerate(self.names)},
                "front": [self.names[i] for i in f], "front_aw_pct": fx.tolist(), "front_tyre_pct": fy.tolist()}


def _compared(plane: Plane, f: np.ndarray, fx: np.ndarray, fy: np.ndarray, xc: float, yc: float,
              along: str) -> tuple[int, int, float, bool]:
    """Setting indices (i, j), weight w and clamping of the compared front point."""
    if along == "aw":  # equal tyre load: position along y (falling): work on the reversed front
        i, j, w, clamped = _segment(yc, fy[::-1])
        n = f.size - 1
        return int(f[n - i]), int(f[n - j]), w, clamped
    i, j, w, clamped = _segment(xc, fx)
    return int(f[i]), int(f[j]), w, clamped


def _percentile_interval(reps: np.ndarray, alpha: float) -> tuple[float, float]:
    """The ``alpha`` and ``1 - alpha`` quantiles of bootstrap replicates (NaN unless there are at
    least two, all finite)."""
    if reps.size >= 2 and np.all(np.isfinite(reps)):
        lo, hi = np.quantile(reps, [alpha, 1 - alpha])
        return float(lo), float(hi)
    return math.nan, math.nan


def _resampled_fronts(plane: Plane, *, seed: int, n_resamples: int) -> tuple[np.ndarray, list]:
    """The bootstrap's road resamples (rows of indices; none with fewer than two roads) and the
    front recomputed on each."""
    n = len(plane.scenarios)
    idx = stats.resample_indices(n, seed=seed, n_resamples=n_resamples) if n >= 2 else np.zeros((0, n), int)
    return idx, [plane.front(row) for row in idx]


def _aw_gain_replicates(xs: np.ndarray, ys: np.ndarray, idx: np.ndarray, fronts: list) -> np.ndarray:
    """A controller's a_w gain at equal tyre load on every resample, against that resample's front."""
    return np.array([interpolate(bx, by, at_y=ys[row].mean()) - xs[row].mean()
                     for row, (_, bx, by) in zip(idx, fronts)])


def front_gains(plane: Plane, controllers: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]], *,
                seed: int = stats.SEED, n_resamples: int = stats.N_RESAMPLES) -> dict[str, dict[str, Any]]:
    """Per controller: its point, both front-relative gains with paired-bootstrap intervals, the compared
    front points, travel and bump-stop flags (see the module docstring)."""
    n = len(plane.scenarios)
    f, fx, fy = plane.front()
    idx, fronts = _resampled_fronts(plane, seed=seed, n_resamples=n_resamples)
    out: dict[str, dict[str, Any]] = {}
    alpha = 0.5 * (1.0 - stats.CONFIDENCE)
    reps_aw: dict[str, np.ndarray] = {}
    for name, (xs, ys, travel, bump) in controllers.items():
        xc, yc = float(xs.mean()), float(ys.mean())
        reps_aw[name] = rep_aw = _aw_gain_replicates(xs, ys, idx, fronts)
        rep_ty = np.array([interpolate(bx, by, at_x=xs[row].mean()) - ys[row].mean()
                           for row, (_, bx, by) in zip(idx, fronts)])
        entry: dict[str, Any] = {"aw_pct": stats.mean_ci(xs, seed=seed).as_dict(),
                                 "tyre_pct": stats.mean_ci(ys, seed=seed).as_dict()}
        for key, along, reps in (("aw_gain_pts", "aw", rep_aw), ("tyre_gain_pts", "tyre", rep_ty)):
            i, j, w, clamped = _compared(plane, f, fx, fy, xc, yc, along)
            if along == "aw":
                per_road = (1 - w) * plane.x[i] + w * plane.x[j] - xs
            else:
                per_road = (1 - w) * plane.y[i] + w * plane.y[j] - ys
            gain = stats.Estimate(float(per_road.mean()), *_percentile_interval(reps, alpha), n,
                                  method="paired bootstrap, front recomputed")
            ref_travel = (1 - w) * plane.travel[i] + w * plane.travel[j]
            with np.errstate(divide="ignore", invalid="ignore"):
                travel_pct = stats.mean_ci(100.0 * (travel / ref_travel - 1.0), seed=seed)
            near = i if w < 0.5 else j
            new_bump = [plane.scenarios[k] for k in range(n) if bump[k] > 0 and plane.bump[near, k] == 0]
            entry[key] = {**gain.as_dict(), "excludes_zero": gain.excludes_zero,
                          "compared": {"settings": [plane.names[i], plane.names[j]], "w": w, "clamped": clamped,
                                       "aw_pct": float(((1 - w) * plane.x[i] + w * plane.x[j]).mean()),
                                       "tyre_pct": float(((1 - w) * plane.y[i] + w * plane.y[j]).mean())},
                          "per_scenario_pts": per_road.tolist(),
                          "travel_vs_compared_pct": travel_pct.as_dict(),
                          "bump_stop_new_scenarios": new_bump,
                          "flag": bool(travel_pct.mean > TRAVEL_FLAG_PCT or new_bump)}
        out[name] = entry
    # paired differences of the a_w gains, on the same resamples of the roads (and of the front)
    for a in out:
        out[a]["aw_gain_minus"] = {}
        for b in out:
            if b == a:
                continue
            est = stats.Estimate(out[a]["aw_gain_pts"]["mean"] - out[b]["aw_gain_pts"]["mean"],
                                 *_percentile_interval(reps_aw[a] - reps_aw[b], alpha), n,
                                 method="paired bootstrap, front recomputed")
            out[a]["aw_gain_minus"][b] = {**est.as_dict(), "excludes_zero": est.excludes_zero}
    return out


def family_gain(plane: Plane, controllers: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
                members: Sequence[str], *, seed: int = stats.SEED,
                n_resamples: int = stats.N_RESAMPLES) -> dict[str, Any]:
    """The a_w gain at equal tyre load of a family of controllers (e.g. one config's training
    seeds): the mean of its members' gains, each at its own tyre load, and the family minus each
    other controller of ``controllers``. The intervals come from the same paired bootstrap as
    :func:`front_gains` (same seed, same resamples of the roads, front recomputed on each), with the
    members' mean taken on every resample. Averaging the members' points instead would compare a
    point that no member rides at, where the front's curvature between their tyre loads counts."""
    missing = [m for m in members if m not in controllers]
    if not members or missing:
        raise ValueError(f"members = {list(members)!r}: each must be one of {list(controllers)}")
    _, fx, fy = plane.front()
    idx, fronts = _resampled_fronts(plane, seed=seed, n_resamples=n_resamples)
    alpha = 0.5 * (1.0 - stats.CONFIDENCE)
    gain = {c: interpolate(fx, fy, at_y=float(ys.mean())) - float(xs.mean()) for c, (xs, ys, *_) in controllers.items()}
    reps = {c: _aw_gain_replicates(xs, ys, idx, fronts) for c, (xs, ys, *_) in controllers.items()}
    fam_gain = float(np.mean([gain[m] for m in members]))
    fam_reps = np.mean([reps[m] for m in members], axis=0)  # empty without resamples, as each member's
    n = len(plane.scenarios)
    method = "paired bootstrap, front recomputed"
    est = stats.Estimate(fam_gain, *_percentile_interval(fam_reps, alpha), n, method=method)
    minus = {}
    for c in controllers:
        if c not in members:
            d = stats.Estimate(fam_gain - gain[c], *_percentile_interval(fam_reps - reps[c], alpha), n, method=method)
            minus[c] = {**d.as_dict(), "excludes_zero": d.excludes_zero}
    return {"members": list(members), "aw_gain_pts": {**est.as_dict(), "excludes_zero": est.excludes_zero},
            "tyre_pct": {m: float(controllers[m][1].mean()) for m in members}, "aw_gain_minus": minus}


# --------------------------------------------------------------------------- cache
#: packages whose code makes the numbers (a change in them starts a new cache file)
_CODE = ("damper", "solvers", "vehicle", "envs", "road", "metrics")


def _code_digest() -> str:
    import shockenv

    root = Path(shockenv.__file__).resolve().parent
    h = hashlib.sha256(shockenv.__version__.encode())
    files = sorted(p for d in _CODE for p in (root / d).rglob("*.py")) + [root / "scenario.py"]
    for p in files:
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def default_cache_dir() -> Path:
    """``$SHOCKENV_CACHE_DIR``, else the user cache directory (platformdirs if installed, else
    ``$XDG_CACHE_HOME`` or ``~/.cache``) ``/shockenv``."""
    env = os.environ.get("SHOCKENV_CACHE_DIR")
    if env:
        return Path(env).expanduser()
    try:
        import platformdirs

        return Path(platformdirs.user_cache_dir("shockenv", appauthor=False))
    except ImportError:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        return Path(base) / "shockenv"


#: env settings a passive setting's metrics do not depend on (what the agent sees, its reward, how long
#: the env could run): left out of the cache key, so suites and observation modes share the cache
_NOT_PHYSICS = ("observation", "reward", "episode_duration_s")


class FrontCache:
    """Per-road metrics of passive settings, one JSON file per environment configuration.

    ``directory`` None: :func:`default_cache_dir`. A directory inside the installed shockenv
    package is refused (``ValueError``)."""

    def __init__(self, env_config: Mapping[str, Any], directory: str | Path | None = None) -> None:
        import shockenv

        self.directory = Path(default_cache_dir() if directory is None else directory).expanduser().resolve()
        pkg = Path(shockenv.__file__).resolve().parent
        agents = Path(__file__).resolve().parents[1]
        for inside in (pkg, agents):
            if self.directory == inside or inside in self.directory.parents:
                raise ValueError(f"front cache directory {str(self.directory)!r}: must not be inside the installed "
                                 f"package ({inside}); pass a user directory (--cache-dir)")
        physics = {k: v for k, v in env_config.items() if k not in _NOT_PHYSICS}
        blob = json.dumps(physics, sort_keys=True, default=str) + _code_digest()
        self.key = hashlib.sha256(blob.encode()).hexdigest()[:20]
        self.path = self.directory / f"front-{self.key}.json"
        self._data: dict[str, dict[str, dict[str, float]]] = {}
        if self.path.is_file():
            try:
                doc = json.loads(self.path.read_text(encoding="utf-8"))
                if doc.get("key") == self.key:
                    self._data = doc.get("entries", {})
            except (OSError, ValueError):
                self._data = {}  # a damaged cache is rebuilt
        self._dirty = False

    @staticmethod
    def scenario_key(scenario: Any) -> str:
        from shockenv.config import to_mapping

        m = {k: v for k, v in to_mapping(scenario).items() if k not in ("name", "split", "description")}
        return hashlib.sha256(json.dumps(m, sort_keys=True, default=str).encode()).hexdigest()[:20]

    def get(self, scenario: Any, setting: str) -> dict[str, float] | None:
        hit = self._data.get(self.scenario_key(scenario), {}).get(setting)
        return None if hit is None else {k: (math.nan if v is None else float(v)) for k, v in hit.items()}

    def put(self, scenario: Any, setting: str, metrics: Mapping[str, float]) -> None:
        self._data.setdefault(self.scenario_key(scenario), {})[setting] = {
            k: (float(metrics[k]) if math.isfinite(metrics[k]) else None) for k in FRONT_KEYS}
        self._dirty = True

    def save(self) -> None:
        """Write the file atomically (a temporary file renamed over it); an unwritable directory is
        reported on stderr, not raised (the cache only saves time)."""
        if not self._dirty:
            return
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            tmp.write_text(json.dumps({"key": self.key, "entries": self._data}), encoding="utf-8")
            os.replace(tmp, self.path)
        except OSError as exc:  # a read-only home: the next run computes the front again
            import sys

            print(f"shockenv benchmark: front cache not written ({exc}); pass --cache-dir to keep it",
                  file=sys.stderr)
            try:
                tmp.unlink()
            except OSError:
                pass
        self._dirty = False
