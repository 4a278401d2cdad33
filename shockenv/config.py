"""Strict mapping of YAML files onto typed, frozen dataclasses.

A configuration is a frozen dataclass whose fields carry type hints. :func:`from_mapping`
checks every value against its hint (no silent coercion, no unknown keys), :func:`to_mapping`
is its inverse, and :func:`apply_overrides` rebuilds a configuration with ``dotted.key=value``
changes so that every check runs again (:func:`parse_overrides` and :func:`set_override` are
the one override engine behind it, also used for the training configuration). Every :class:`ConfigError` names the full dotted key,
the offending value and what was expected.

The YAML loader is PyYAML's safe loader with two fixes of YAML 1.1 traps: exponent floats
without a dot or without a sign (``1e-3``, ``5E+6``, ``1.0e3``) are floats, not strings, and
only ``true``/``false`` are booleans (``yes``, ``no``, ``on``, ``off`` stay strings).
Duplicate keys in a mapping are an error.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import math
import re
import types
import typing
from collections.abc import Mapping, Sequence
from os import PathLike
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import yaml

__all__ = [
    "ConfigError",
    "apply_overrides",
    "dump_yaml",
    "from_mapping",
    "load_config",
    "load_yaml_file",
    "override_schema",
    "parse_overrides",
    "set_override",
    "to_mapping",
]

T = TypeVar("T")
StrPath = str | PathLike[str]


class ConfigError(ValueError):
    """A configuration value, key or file is invalid; the message says where and why."""


# --------------------------------------------------------------------------- YAML loading
class _StrictLoader(yaml.SafeLoader):
    """Safe loader: exponent floats are floats, only true/false are bools, no duplicate keys."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:  # unhashable key: the base constructor reports it
                continue
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping", node.start_mark,
                    f"found duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


_BOOL_TAG = "tag:yaml.org,2002:bool"
_StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != _BOOL_TAG]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_StrictLoader.add_implicit_resolver(
    _BOOL_TAG, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def _parse_yaml(text: str, source: str) -> Any:
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise ConfigError(f"{source}: invalid YAML: {exc}") from None


def _deep_merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """Merge ``override`` over ``base``: mappings merge key by key, other values replace."""
    merged = dict(base)
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = _deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def load_yaml_file(path: StrPath) -> dict[str, Any]:
    """Load a YAML mapping, resolving ``extends:`` inheritance.

    Parameters
    ----------
    path : str or os.PathLike
        The YAML file. A top-level ``extends: other.yaml`` (relative to this file) loads that
        file first and deep-merges this file's mapping over it; the key is then removed.

    Returns
    -------
    dict
        The merged top-level mapping.

    Raises
    ------
    ConfigError
        If a file is missing or not valid YAML, its top level is not a mapping, ``extends`` is
        not a string, or the ``extends`` chain has a cycle.
    """
    return _load_chain(Path(path), ())


def _load_chain(path: Path, chain: tuple[Path, ...]) -> dict[str, Any]:
    resolved = path.resolve()
    if resolved in chain:
        cycle = " -> ".join(str(p) for p in (*chain, resolved))
        raise ConfigError(f"{path}: 'extends' cycle: {cycle}")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read config file: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a UTF-8 text file (byte {exc.object[exc.start:exc.start + 1]!r} "
                          f"at offset {exc.start})") from None
    data = _parse_yaml(text, str(path))
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {data!r}")
    if "extends" not in data:
        return data
    parent = data.pop("extends")
    if not isinstance(parent, str) or not parent:
        raise ConfigError(f"{path}: extends: expected a file name (str), got {parent!r}")
    return _deep_merge(_load_chain(path.parent / parent, (*chain, resolved)), data)


# --------------------------------------------------------------------------- mapping -> dataclass
def _where(key: str) -> str:
    return key or "<top level>"


def _mismatch(key: str, value: Any, expected: str) -> ConfigError:
    got = f"{value!r} ({type(value).__name__})"
    return ConfigError(f"{_where(key)}: expected {expected}, got {got}")


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def _unknown_keys(path: str, unknown: Sequence[Any], valid: Sequence[str]) -> ConfigError:
    names = ", ".join(_join(path, str(k)) for k in unknown)
    hints = [f"{k!s} -> {m[0]}" for k in unknown
             if (m := difflib.get_close_matches(str(k), valid, n=1))]
    hint = f" (did you mean: {', '.join(hints)}?)" if hints else ""
    return ConfigError(f"unknown key(s) {names}{hint}; valid keys at {_where(path)}: "
                       f"{', '.join(valid) or '(none)'}")


def from_mapping(cls: type[T], data: Any, *, path: str = "") -> T:
    """Build the frozen dataclass ``cls`` from a mapping, checking every value's type.

    Parameters
    ----------
    cls : type
        A frozen dataclass. Field types may be ``float``, ``int``, ``bool``, ``str``,
        ``Literal[...]``, a string-valued ``enum.Enum``, another frozen dataclass (built from a
        nested mapping), ``tuple[X, ...]`` or ``tuple[X, Y]`` (from a list), and ``X | None``.
    data : Mapping
        Field names to values. Missing keys take the field default.
    path : str, optional
        Dotted key of ``data`` inside the whole configuration, used in error messages.

    Returns
    -------
    cls
        The new instance.

    Raises
    ------
    ConfigError
        On an unknown or missing key, a value of the wrong type, a non-finite float, or a
        ``ValueError``/``TypeError`` from the dataclass's own validation.
    TypeError
        If ``cls`` is not a frozen dataclass or a field has an unsupported type.
    """
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)
            and cls.__dataclass_params__.frozen):  # type: ignore[attr-defined]
        raise TypeError(f"{cls!r} is not a frozen dataclass")
    if not isinstance(data, Mapping):
        raise _mismatch(path, data, f"a mapping for {cls.__name__}")
    hints = typing.get_type_hints(cls)
    fields = [f for f in dataclasses.fields(cls) if f.init]
    valid = [f.name for f in fields]
    unknown = [k for k in data if k not in valid]
    if unknown:
        raise _unknown_keys(path, unknown, valid)
    kwargs: dict[str, Any] = {}
    for f in fields:
        key = _join(path, f.name)
        if f.name in data:
            kwargs[f.name] = _convert(hints[f.name], data[f.name], key)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ConfigError(f"{key}: missing required key ({_type_name(hints[f.name])})")
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"{_where(path)}: invalid {cls.__name__}: {exc}") from exc


def _type_name(tp: Any) -> str:
    return tp.__name__ if isinstance(tp, type) else str(tp).replace("typing.", "")


def _convert(tp: Any, value: Any, key: str) -> Any:
    """Check ``value`` against the type hint ``tp`` and return it in that type."""
    if isinstance(value, np.generic):  # np.float32, np.int64, np.bool_, np.str_: as the Python scalar
        value = value.item()
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is typing.Union or origin is types.UnionType:
        if value is None and type(None) in args:
            return None
        options = [a for a in args if a is not type(None)]
        errors = []
        for option in options:
            try:
                return _convert(option, value, key)
            except ConfigError as exc:
                errors.append(exc)
        if len(errors) == 1:
            raise errors[0]
        raise _mismatch(key, value, " or ".join(_type_name(a) for a in args))
    if origin is typing.Literal:
        if any(value == a and type(value) is type(a) for a in args):
            return value
        raise _mismatch(key, value, f"one of {', '.join(repr(a) for a in args)}")
    if origin is tuple:
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            raise _mismatch(key, value, f"a list for {_type_name(tp)}")
        variadic = len(args) == 2 and args[1] is Ellipsis
        if not variadic and len(args) != len(value):
            raise _mismatch(key, value, f"a list of {len(args)} items for {_type_name(tp)}")
        item_types = [args[0]] * len(value) if variadic else args
        items = enumerate(zip(item_types, value))
        return tuple(_convert(t, v, f"{key}[{i}]") for i, (t, v) in items)
    if tp is bool:
        if isinstance(value, bool):
            return value
        raise _mismatch(key, value, "true or false")
    if tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return int(value)
        raise _mismatch(key, value, "an int")
    if tp is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not math.isfinite(value):
                raise _mismatch(key, value, "a finite float")
            return float(value)
        raise _mismatch(key, value, "a float")
    if tp is str:
        if isinstance(value, str):
            return value
        raise _mismatch(key, value, "a string")
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        if isinstance(value, tp):
            return value
        choices = [m.value for m in tp]
        if isinstance(value, str) and value in choices:
            return tp(value)
        raise _mismatch(key, value, f"one of {', '.join(repr(c) for c in choices)}")
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return from_mapping(tp, value, path=key)
    raise TypeError(f"{key}: unsupported config field type {tp!r}")


# --------------------------------------------------------------------------- dataclass -> mapping
def to_mapping(obj: Any) -> dict[str, Any]:
    """Convert a dataclass instance to plain nested dicts, lists and scalars.

    Parameters
    ----------
    obj : dataclass instance
        The configuration.

    Returns
    -------
    dict
        Only ``dict``, ``list``, ``str``, ``float``, ``int``, ``bool`` and ``None``; enums become
        their values. ``from_mapping(type(obj), to_mapping(obj)) == obj``.
    """
    if not dataclasses.is_dataclass(obj) or isinstance(obj, type):
        raise TypeError(f"expected a dataclass instance, got {obj!r}")
    return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return to_mapping(value)
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    for kind in (bool, int, float, str):  # plain builtins, e.g. numpy.float64 -> float
        if isinstance(value, kind):
            return kind(value)
    return value


def dump_yaml(obj: Any, path: StrPath) -> None:
    """Write ``to_mapping(obj)`` to ``path`` as YAML (keys in field order)."""
    with open(path, "w", encoding="utf-8") as stream:
        yaml.safe_dump(to_mapping(obj), stream, sort_keys=False)


# --------------------------------------------------------------------------- overrides
# The one override engine of the project: ``--set``/``overrides=[...]`` of the env, the CLI and
# the training configuration all go through parse_overrides + set_override.
OverrideSchema = Mapping[str, Any]
"""Keys an override may set: name -> the sub-section's schema, or ``None`` (a leaf or a
free-form mapping, whose contents are checked when the configuration is built)."""


def _parse_override(item: str) -> tuple[str, Any]:
    if not isinstance(item, str):
        raise ConfigError(f"override {item!r}: expected a 'dotted.key=value' string, got {type(item).__name__}")
    key, sep, text = item.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"override {item!r}: expected 'dotted.key=value'")
    return key, _parse_yaml(text, f"override {key}")


def parse_overrides(overrides: Mapping[str, Any] | Sequence[str] | str | None) -> list[tuple[str, Any]]:
    """``(dotted_key, value)`` pairs of overrides given as a mapping, ``key=value`` strings or one string.

    String values are read as YAML scalars (``1e-6`` is a float, ``full`` a str, ``true`` a
    bool, ``[1, 2]`` a list); mapping values are used as given.

    Raises
    ------
    ConfigError
        On a malformed string, a non-string key, or overrides of another type.
    """
    if overrides is None:
        return []
    if isinstance(overrides, str):
        overrides = [overrides]
    if isinstance(overrides, Mapping):
        bad = [k for k in overrides if not isinstance(k, str) or not k.strip()]
        if bad:
            raise ConfigError(f"override key {bad[0]!r}: expected a non-empty dotted key (str)")
        return [(k.strip(), v) for k, v in overrides.items()]
    if not isinstance(overrides, Sequence):
        raise ConfigError(f"overrides = {overrides!r}: expected a mapping or a list of 'dotted.key=value' strings")
    return [_parse_override(item) for item in overrides]


def override_schema(cls: type) -> dict[str, Any]:
    """The :data:`OverrideSchema` of a dataclass: its fields, dataclass fields (also ``X | None``)
    as sub-sections, every other field a leaf."""
    hints = typing.get_type_hints(cls)
    schema: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        tp = hints[f.name]
        if typing.get_origin(tp) in (typing.Union, types.UnionType):
            options = [a for a in typing.get_args(tp) if a is not type(None)]
            tp = options[0] if len(options) == 1 else tp
        schema[f.name] = override_schema(tp) if isinstance(tp, type) and dataclasses.is_dataclass(tp) else None
    return schema


def set_override(data: dict[str, Any], key: str, value: Any, schema: OverrideSchema | None = None) -> None:
    """Set the dotted ``key`` of the nested mapping ``data`` to ``value``, in place.

    Each part of the key must name a section (a mapping) on the way and be a key of ``schema``
    where the schema has one (``None``: any key). A missing or unset (``None``) section on the
    way starts empty, to be filled with its defaults when the configuration is built. A mapping
    set on a mapping merges into it key by key; any other value replaces.

    Raises
    ------
    ConfigError
        ``override <key>: ...`` naming an unknown part (with the valid keys) or a part that is a
        value, not a section.
    """
    node, parts = data, key.split(".")
    for depth, part in enumerate(parts):
        here = ".".join(parts[:depth])
        if not isinstance(node, dict):
            raise ConfigError(f"override {key}: {_where(here)} is {node!r}, not a section")
        if isinstance(schema, Mapping):
            if part not in schema:
                raise ConfigError(f"override {key}: {_unknown_keys(here, [part], list(schema))}")
            schema = schema[part]
        if depth == len(parts) - 1:
            old = node.get(part)
            node[part] = (_deep_merge(old, value)
                          if isinstance(old, dict) and isinstance(value, Mapping) else value)
        else:
            if node.get(part) is None:
                node[part] = {}
            node = node[part]


def apply_overrides(obj: T, overrides: Mapping[str, Any] | Sequence[str] | str) -> T:
    """Return a copy of the frozen dataclass ``obj`` with dotted keys changed.

    Parameters
    ----------
    obj : frozen dataclass instance
        The configuration to start from.
    overrides : Mapping or sequence of str
        Either dotted keys mapped to values (used as given), or ``"dotted.key=value"``
        strings as from ``--set`` on a command line, whose values are read as YAML scalars
        (``1e-6`` is a float, ``full`` a str, ``true`` a bool, ``[1, 2]`` a list). A single
        string is one override. A mapping set on a section merges into it.

    Returns
    -------
    same type as ``obj``
        Rebuilt with :func:`from_mapping`, so all type checks and validation run again.

    Raises
    ------
    ConfigError
        On a malformed string, an unknown dotted key, or a value the field rejects.
    """
    items = parse_overrides(overrides)
    data = to_mapping(obj)
    schema = override_schema(type(obj))
    for key, value in items:
        set_override(data, key, value, schema)
    return from_mapping(type(obj), data)


def load_config(cls: type[T], path: StrPath,
                overrides: Mapping[str, Any] | Sequence[str] | None = None) -> T:
    """Load a YAML file (with ``extends``) into ``cls`` and apply optional overrides.

    Parameters
    ----------
    cls : type
        The frozen dataclass to build.
    path : str or os.PathLike
        The YAML file.
    overrides : Mapping or sequence of str, optional
        As for :func:`apply_overrides`.

    Returns
    -------
    cls
        The validated configuration.

    Raises
    ------
    ConfigError
        On any invalid file, key or value; the message starts with the file path.
    """
    data = load_yaml_file(path)
    try:
        config = from_mapping(cls, data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    if overrides:
        try:
            config = apply_overrides(config, overrides)
        except ConfigError as exc:
            raise ConfigError(f"{path} (with overrides): {exc}") from None
    return config
