"""Ray RLlib engine for training: ``shockenv train --engine rllib`` (see ``agents/rllib/train.py``).

``config``: the typed run configuration (ray-free), ``train``: training and the Ray Tune sweep,
``policy``: a trained run's RLModule as a ``Controller`` for ``shockenv evaluate``. Ray is
imported only inside the functions that need it; the rllib extra (``pip install
"shockenv[rllib]"``) pins gymnasium 1.2.2, so it lives in a venv apart from the train extra's SB3.
"""

from .config import RLlibConfig, load_rllib_config
from .policy import RLlibController, is_rllib_run, load_rllib_run

__all__ = ["RLlibConfig", "RLlibController", "is_rllib_run", "load_rllib_config", "load_rllib_run"]
