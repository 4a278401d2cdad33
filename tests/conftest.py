"""Test-session set-up shared by every test module."""

import os

# Several test modules import torch (through stable-baselines3) before shockenv; torch's OpenMP
# runtime reads its wait policy when it loads, so set it here, first, as a user's shell would.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
