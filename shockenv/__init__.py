"""shockenv: semi-active suspension RL environment with a physical monotube damper model.

``import shockenv`` registers ``MonoShock-v0`` with Gymnasium::

    import gymnasium, shockenv
    env = gymnasium.make("MonoShock-v0")
"""

__version__ = "0.1.0"


def _register() -> None:
    from gymnasium.envs.registration import register, registry

    if "MonoShock-v0" not in registry:
        register(id="MonoShock-v0", entry_point="shockenv.envs.monoshock:MonoShockEnv",
                 vector_entry_point="shockenv.envs.vector:MonoShockVectorEnv", max_episode_steps=2000)


_register()
