"""shockenv: semi-active suspension RL environment with a physical monotube damper model."""

__version__ = "0.1.0"
