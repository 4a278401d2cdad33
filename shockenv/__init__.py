"""shockenv: semi-active suspension RL environment with a physical monotube damper model.

``import shockenv`` registers ``MonoShock-v0`` and ``MonoShockPreview-v0`` (the sensors
observation plus a noisy road preview, :data:`PREVIEW_OBSERVATION`) with Gymnasium::

    import gymnasium, shockenv
    env = gymnasium.make("MonoShock-v0")
"""

import os
import sys

__version__ = "0.1.0"

#: numba threading layers shockenv prefers, in order, unless the user chose one
THREADING_LAYER_PRIORITY = ("tbb", "workqueue", "omp")


#: the TBB runtime numba's tbb layer links by name, per platform (numba.np.ufunc.parallel)
_TBB_LIBRARY = {"linux": "libtbb.so.12", "darwin": "libtbb.12.dylib", "win32": "tbb12.dll"}


def _load_pip_tbb() -> None:
    """Load the TBB runtime of the ``tbb`` package (a dependency on x86-64), if installed, by its path.

    pip puts its libraries in the environment's ``lib`` (``Library/bin`` on Windows), where the
    dynamic loader does not look, so in a virtualenv numba's tbb layer, which links the runtime
    by name, fails to load and numba silently takes the next layer. A library already loaded
    under that name is what the loader hands out, so loading it here first is enough."""
    name = _TBB_LIBRARY.get(sys.platform)
    if name is None:
        return
    from importlib import metadata

    try:
        files = metadata.distribution("tbb").files or ()
    except metadata.PackageNotFoundError:
        return
    for f in files:
        if f.name == name:
            import ctypes

            try:
                ctypes.CDLL(str(f.locate()), mode=getattr(ctypes, "RTLD_GLOBAL", 0))
            except OSError:  # another platform's build, or a broken install: numba falls back
                pass
            return


def _choose_threading_layer() -> None:
    """The batched env runs numba's parallel loops. On numba's OpenMP layer idle workers spin by
    default, and ``OMP_WAIT_POLICY`` only counts if set before the OpenMP runtime loads, which
    torch does at its own import: a policy set here depended on import order (torch first: the
    env 4-12x slower on a busy machine). So shockenv prefers numba's own layers, ``tbb`` (the
    ``tbb`` package, a dependency on x86-64; loaded by ``_load_pip_tbb``), else ``workqueue``
    (idle workers block; no OpenMP runtime, no environment, no import order), unless the user
    set ``NUMBA_THREADING_LAYER`` or ``NUMBA_THREADING_LAYER_PRIORITY``. numba reads it at its
    first parallel launch; if numba is already imported its config is set too. ``workqueue`` may
    not be entered by two threads at once: shockenv serialises its own launches
    (``shockenv.envs.core``)."""
    if os.environ.get("NUMBA_THREADING_LAYER") not in ("omp", "workqueue"):
        _load_pip_tbb()  # numba may pick tbb (shockenv's priority, the user's, or "safe"): let it find it
    if os.environ.get("NUMBA_THREADING_LAYER") or os.environ.get("NUMBA_THREADING_LAYER_PRIORITY"):
        return
    os.environ["NUMBA_THREADING_LAYER_PRIORITY"] = " ".join(THREADING_LAYER_PRIORITY)
    numba = sys.modules.get("numba")
    if numba is not None and getattr(numba.config, "THREADING_LAYER", "default") == "default":
        numba.config.THREADING_LAYER_PRIORITY = list(THREADING_LAYER_PRIORITY)


def _warn_if_torch_spins() -> None:
    """torch loads its own OpenMP runtime at import, which reads ``OMP_WAIT_POLICY`` then: imported
    before shockenv with the variable unset, its idle threads spin and starve a vector env and the
    learner sharing the cores (measured: learner + 256-car vector env on two cores, 1.4k against
    10.5k steps/s). Nothing set now reaches that runtime, so say how to avoid it."""
    if "torch" in sys.modules and "OMP_WAIT_POLICY" not in os.environ:
        import warnings

        warnings.warn("torch was imported before shockenv with OMP_WAIT_POLICY unset: torch's OpenMP threads "
                      "spin while idle, which slows a learner and a vector env sharing the cores several-fold; "
                      "set OMP_WAIT_POLICY=PASSIVE in the environment (or import shockenv first)", RuntimeWarning,
                      stacklevel=3)


_choose_threading_layer()
_warn_if_torch_spins()
# OpenMP runtimes loaded after this import (torch's, when shockenv comes first) wait passively
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from . import _jit  # noqa: E402,F401  (numba's cache location, chosen before numba loads)


#: MonoShockPreview-v0's observation: the sensors mode plus a noisy road preview (README "Road
#: preview"). Rows every 0.5 m from 0.5 to 5 m: the nearest row lies beyond the distance covered
#: during the valve's ~10 ms lag plus one 5 ms control step at every benchmark speed (0.15 m at
#: 10 m/s, 0.45 m at 30 m/s), the 0.5 m spacing resolves road wavelengths down to 1 m (10 Hz at
#: 10 m/s, above the ~9 Hz wheel hop), and 5 m is 0.5 s ahead at 10 m/s and 0.17 s at 30 m/s,
#: more than a body period's quarter at the lower speeds. Noise 2 mm per row and step: the
#: millimetre order of a stereo camera's or lidar's road-height estimate a few metres ahead
#: (white here; a real sensor's error is also correlated and biased). agents/controllers.py
#: (skyhook_preview) runs on the same observation.
#: The speed row turns a preview distance into a time ahead, and the velocity estimates give a
#: policy without memory the body velocity skyhook integrates (observation.sensor_speed,
#: sensor_estimates: both made from what every controller may read).
PREVIEW_OBSERVATION: dict = {"mode": "sensors",
                             "preview_distances_m": (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0),
                             "preview_noise_std_m": 0.002, "sensor_speed": True, "sensor_estimates": True}


def _register() -> None:
    from gymnasium.envs.registration import register, registry

    if "MonoShock-v0" not in registry:
        register(id="MonoShock-v0", entry_point="shockenv.envs.monoshock:MonoShockEnv",
                 vector_entry_point="shockenv.envs.vector:MonoShockVectorEnv", max_episode_steps=2000)
    if "MonoShockPreview-v0" not in registry:
        # the same env with PREVIEW_OBSERVATION as its starting config: obs_mode= and overrides= apply
        # on top of it as usual (e.g. overrides=["observation.preview_noise_std_m=0"]); a config=
        # argument replaces it whole
        register(id="MonoShockPreview-v0", entry_point="shockenv.envs.monoshock:MonoShockEnv",
                 vector_entry_point="shockenv.envs.vector:MonoShockVectorEnv", max_episode_steps=2000,
                 kwargs={"config": {"observation": {k: list(v) if isinstance(v, tuple) else v
                                                    for k, v in PREVIEW_OBSERVATION.items()}}})


_register()
