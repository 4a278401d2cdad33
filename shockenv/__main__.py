"""``python -m shockenv``: the ``shockenv`` command line (see :mod:`shockenv.cli`)."""

import sys

from .cli import main

sys.exit(main())
