"""Shipped parameter files: damper and vehicle sets, env defaults, benchmark suites, controller
gains and training configs (YAML). Installed as ``shockenv.configs``; read through
:mod:`shockenv.resources`."""
