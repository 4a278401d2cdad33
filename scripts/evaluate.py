"""Evaluate a trained run in the benchmark harness (the code lives in ``agents/evaluate.py``).

    python scripts/evaluate.py RUN_DIR        # same as: shockenv evaluate RUN_DIR
"""

from shockenv.agents.evaluate import main, run  # noqa: F401

if __name__ == "__main__":
    raise SystemExit(main())
