"""The line-up: controller names, import paths and instances, each with its declared signals.

A controller is given as a known name (:func:`shockenv.agents.controllers.available_controllers`),
as an import path ``package.module:Attribute`` (a class, or a factory, called with the gains
of ``--gains``; or an instance, used as is), or as an instance. Every controller must declare its
``signals`` (``shockenv.agents.base``): a controller without a declaration is rejected here.
"""

from __future__ import annotations

import dataclasses
import importlib
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from shockenv.config import ConfigError, load_yaml_file

from ..base import SignalError, declared_signals, signal_class
from ..controllers import make_controller
from ._json import jsonable

#: the controller every vs-reference metric is compared with (and the plane's 100 %)
REFERENCE = "passive_nominal"
_NAME = re.compile(r"^[A-Za-z0-9_.\-]+$")
_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*:[A-Za-z_][A-Za-z0-9_.]*$")


def is_import_path(spec: str) -> bool:
    """``package.module:Attribute``?"""
    return isinstance(spec, str) and bool(_PATH.match(spec))


def load_gains(path: str | Path | None) -> dict[str, Any]:
    """A gains YAML (a mapping of keyword arguments); ConfigError naming the file otherwise."""
    if path is None:
        return {}
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: no such gains file")
    data = load_yaml_file(p)
    if not isinstance(data, Mapping):
        raise ConfigError(f"{p}: a gains file must be a mapping of keyword arguments, got {type(data).__name__}")
    return dict(data)


def load_controller(spec: str, gains: Mapping[str, Any] | None = None) -> Any:
    """The controller at import path ``spec`` (``package.module:Attribute``): a class or factory is
    called with ``**gains``; an instance is used as is (``gains`` must then be empty). The result
    must have ``reset``, ``act`` and a ``signals`` declaration."""
    if not is_import_path(spec):
        raise ValueError(f"controller {spec!r}: an import path reads 'package.module:Attribute'")
    module_name, attr = spec.split(":", 1)
    try:
        obj = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f"controller {spec!r}: cannot import {module_name!r}: {exc}") from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ValueError(f"controller {spec!r}: module {module_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    gains = dict(gains or {})
    if isinstance(obj, type) or (callable(obj) and not _is_controller(obj)):
        try:
            ctrl = obj(**gains)
        except TypeError as exc:
            raise ValueError(f"controller {spec!r}: {attr}(**gains) failed: {exc} (gains: {sorted(gains)})") from None
    else:
        if gains:
            raise ValueError(f"controller {spec!r} is an instance: it takes no gains (got {sorted(gains)})")
        ctrl = obj
    if not _is_controller(ctrl):
        raise TypeError(f"controller {spec!r}: {type(ctrl).__name__} has no reset(env, dt_s) and act(obs, info)")
    declared_signals(ctrl)
    return ctrl


def _is_controller(obj: Any) -> bool:
    return callable(getattr(obj, "act", None)) and callable(getattr(obj, "reset", None)) and not isinstance(obj, type)


def _name_of(spec: str, ctrl: Any) -> str:
    name = getattr(ctrl, "name", None)
    if isinstance(name, str) and _NAME.match(name) and name not in ("passive_valves",):
        return name
    return spec.split(":", 1)[1].split(".")[-1]


def resolve_controllers(controllers: Sequence[str] | Mapping[str, Any] | None,
                        agents_dir: str | Path | None = None, *,
                        gains: Mapping[str, Mapping[str, Any]] | None = None) -> dict[str, Any]:
    """Name -> controller instance, :data:`REFERENCE` always first.

    ``controllers``: names or import paths, or a mapping name -> a Controller instance (used as
    is; it must pickle for ``workers > 1``), a mapping of gains for a known name, or None (that
    name's defaults and YAML). None means ``DEFAULT_CONTROLLERS``. ``gains``: per name or import
    path, keyword arguments (``--gains``). Every controller's signals declaration is checked
    (:class:`shockenv.agents.base.SignalError`).
    """
    from ..controllers import DEFAULT_CONTROLLERS

    if controllers is None:
        controllers = list(DEFAULT_CONTROLLERS)
    if isinstance(controllers, str):
        controllers = [controllers]
    gains = dict(gains or {})
    items = list(controllers.items()) if isinstance(controllers, Mapping) else [(n, None) for n in controllers]
    out: dict[str, Any] = {}
    for name, spec in items:
        if spec is None and is_import_path(name):
            ctrl = load_controller(name, gains.pop(name, None))
            name = _name_of(name, ctrl)
        elif not isinstance(name, str) or not _NAME.match(name):
            raise ValueError(f"controller name {name!r}: must be letters, digits, '_', '-' or '.', or an import "
                             f"path 'package.module:Attribute'")
        elif spec is None or isinstance(spec, Mapping):
            ctrl = make_controller(name, spec if spec is not None else gains.pop(name, None), agents_dir=agents_dir)
        elif _is_controller(spec):
            ctrl = spec
        else:
            raise TypeError(f"controller {name!r}: expected a Controller, a mapping of gains or None, "
                            f"got {type(spec).__name__}")
        if name in out:
            raise ValueError(f"controller {name!r} given twice")
        declared_signals(ctrl)
        out[name] = ctrl
    if gains:
        raise ValueError(f"gains given for {sorted(gains)}, which are not in the line-up")
    if REFERENCE not in out:
        out = {REFERENCE: make_controller(REFERENCE, agents_dir=agents_dir), **out}
    else:
        out = {REFERENCE: out.pop(REFERENCE), **out}
    return out


def controller_params(controller: Any) -> dict[str, Any]:
    """The init fields of a dataclass controller, else its type name."""
    if dataclasses.is_dataclass(controller):
        return {f.name: jsonable(getattr(controller, f.name)) for f in dataclasses.fields(controller) if f.init}
    return {"type": f"{type(controller).__module__}.{type(controller).__qualname__}"}


def controller_signals(controller: Any) -> dict[str, Any]:
    """``{"signals": [...], "signal_class": ...}`` of a controller."""
    sig = declared_signals(controller)
    return {"signals": list(sig), "signal_class": signal_class(sig)}


__all__ = ["REFERENCE", "SignalError", "controller_params", "controller_signals", "is_import_path", "load_controller",
           "load_gains", "resolve_controllers"]
