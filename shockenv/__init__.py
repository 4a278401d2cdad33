"""shockenv: semi-active suspension RL environment with a physical monotube damper model.

``import shockenv`` registers ``MonoShock-v0`` with Gymnasium::

    import gymnasium, shockenv
    env = gymnasium.make("MonoShock-v0")
"""

import os

__version__ = "0.1.0"

# The batched env runs numba's parallel loops on the OpenMP layer, whose idle threads spin by
# default; on a busy machine (the RL learner on the same cores) that stalls the env ~10x.
# Passive waiting costs nothing measurable when the cores are free. Set before numba starts it.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from . import _jit  # noqa: E402,F401  (numba's cache location, chosen before numba loads)


def _register() -> None:
    from gymnasium.envs.registration import register, registry

    if "MonoShock-v0" not in registry:
        register(id="MonoShock-v0", entry_point="shockenv.envs.monoshock:MonoShockEnv",
                 vector_entry_point="shockenv.envs.vector:MonoShockVectorEnv", max_episode_steps=2000)


_register()
