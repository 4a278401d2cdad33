"""Train a damping policy with Stable-Baselines3 (the code lives in ``agents/train.py``).

    python scripts/train.py --algo sac        # same as: shockenv train --algo sac
"""

from shockenv.agents.train import main, run  # noqa: F401

if __name__ == "__main__":
    raise SystemExit(main())
