"""Road profiles for the quarter-car simulation (SI units: m, m/s, s, cycles/m).

- :class:`RoadProfile`: sampled height over distance with ``height``, ``slope``, ``preview`` and
  ``at_speed`` (a :class:`TimeProfile` giving ``z_r(t)`` and ``dz_r/dt``).
- ISO 8608 random roads: :data:`ISO8608_GD_N0`, :func:`psd_displacement`,
  :func:`displacement_rms`, :func:`generate_iso8608` (randomness only from a caller's
  ``numpy.random.Generator``) and :func:`iso8608_road`, the simulation's roads on a 5 cm grid.
- Deterministic events: :func:`flat`, :func:`bump`, :func:`speed_hump`, :func:`pothole`,
  :func:`step`, :func:`sine`, :func:`swept_sine`; random ones scattered over a road:
  :func:`scatter_events`.
- Composition and I/O: :func:`concatenate`, :func:`sequence`, :func:`from_csv`,
  :meth:`RoadProfile.to_csv`.

Example
-------
>>> import numpy as np
>>> from shockenv import road
>>> rng = np.random.default_rng(0)
>>> track = road.sequence([road.generate_iso8608(rng, "C", 500.0), road.speed_hump()],
...                       gap_m=20.0, lead_in_m=10.0, lead_out_m=20.0)
>>> t_s, z_m, zdot_mps = track.at_speed(15.0, dt_s=0.001)
"""

from shockenv.road.events import (
    EDGES,
    RANDOM_EVENT_RANGES,
    bump,
    flat,
    pothole,
    random_event,
    scatter_events,
    sequence,
    sine,
    speed_hump,
    step,
    swept_sine,
)
from shockenv.road.iso8608 import (
    DEFAULT_N_MAX,
    ISO8608_GD_N0,
    N0,
    ROAD_DX_M,
    WAVINESS,
    displacement_rms,
    gd_n0,
    generate_iso8608,
    iso8608_road,
    psd_displacement,
)
from shockenv.road.profile import RoadProfile, TimeProfile, concatenate, from_csv

__all__ = [
    "DEFAULT_N_MAX",
    "EDGES",
    "ISO8608_GD_N0",
    "N0",
    "RANDOM_EVENT_RANGES",
    "ROAD_DX_M",
    "WAVINESS",
    "RoadProfile",
    "TimeProfile",
    "bump",
    "concatenate",
    "displacement_rms",
    "flat",
    "from_csv",
    "gd_n0",
    "generate_iso8608",
    "iso8608_road",
    "pothole",
    "psd_displacement",
    "random_event",
    "scatter_events",
    "sequence",
    "sine",
    "speed_hump",
    "step",
    "swept_sine",
]
