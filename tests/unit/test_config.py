"""Tests of the strict YAML -> frozen dataclass configuration layer."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Optional

import pytest

from shockenv.config import (
    ConfigError,
    apply_overrides,
    dump_yaml,
    from_mapping,
    load_config,
    load_yaml_file,
    to_mapping,
)


class Fidelity(enum.Enum):
    FULL = "full"
    REDUCED = "reduced"


@dataclass(frozen=True)
class Valve:
    blow_off_pressure: float = 5.0e6
    bleed_area: float = 1.0e-6
    stages: int = 2

    def __post_init__(self) -> None:
        if self.blow_off_pressure < 0:
            raise ValueError(f"blow_off_pressure must be >= 0, got {self.blow_off_pressure}")


@dataclass(frozen=True)
class Gas:
    pressure: float
    polytropic_index: float = 1.4


@dataclass(frozen=True)
class Damper:
    gas: Gas
    valve: Valve = field(default_factory=Valve)
    name: str = "thesis"
    mode: Literal["full", "reduced"] = "full"
    fidelity: Fidelity = Fidelity.FULL
    enabled: bool = True
    bore: tuple[float, ...] = (0.036,)
    stroke_limits: tuple[float, float] = (-0.05, 0.05)
    seeds: tuple[int, ...] = ()
    note: str | None = None
    max_time: Optional[float] = None
    rebound_valve: Valve | None = None


def make_data(**changes: object) -> dict[str, object]:
    data: dict[str, object] = {"gas": {"pressure": 2.5e6}}
    data.update(changes)
    return data


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


# --------------------------------------------------------------------------- happy path
def test_from_mapping_builds_nested_typed_instance() -> None:
    cfg = from_mapping(Damper, {
        "gas": {"pressure": 2_500_000},  # an int is accepted for a float and converted
        "valve": {"bleed_area": 2e-6, "stages": 3},
        "mode": "reduced",
        "fidelity": "reduced",
        "enabled": False,
        "bore": [0.036, 0.011],
        "stroke_limits": [-0.04, 0.06],
        "seeds": [1, 2],
        "note": None,
        "max_time": 10,
    })
    assert cfg.gas == Gas(pressure=2.5e6)
    assert isinstance(cfg.gas.pressure, float)
    assert cfg.valve == Valve(bleed_area=2e-6, stages=3)
    assert cfg.mode == "reduced" and cfg.fidelity is Fidelity.REDUCED and cfg.enabled is False
    assert cfg.bore == (0.036, 0.011) and cfg.stroke_limits == (-0.04, 0.06)
    assert cfg.seeds == (1, 2) and cfg.note is None and cfg.max_time == 10.0


def test_missing_keys_take_defaults() -> None:
    cfg = from_mapping(Damper, make_data())
    assert cfg == Damper(gas=Gas(pressure=2.5e6))


def test_optional_section_is_built_from_mapping() -> None:
    cfg = from_mapping(Damper, make_data(rebound_valve={"stages": 1}))
    assert cfg.rebound_valve == Valve(stages=1)


def test_non_frozen_dataclass_is_rejected() -> None:
    @dataclass
    class Loose:
        x: float = 1.0

    with pytest.raises(TypeError, match="frozen"):
        from_mapping(Loose, {})


# --------------------------------------------------------------------------- error paths
def test_unknown_top_level_key_is_named() -> None:
    with pytest.raises(ConfigError, match="unknown") as info:
        from_mapping(Damper, make_data(nmae="x", extra=1))
    message = str(info.value)
    assert "nmae" in message and "extra" in message
    assert "name" in message and "valve" in message  # valid keys are listed


def test_unknown_nested_key_is_named_with_dotted_path() -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(Damper, make_data(valve={"blow_of_pressure": 1.0}))
    message = str(info.value)
    assert "valve.blow_of_pressure" in message
    assert "blow_off_pressure" in message  # suggested and listed


@pytest.mark.parametrize(
    ("data", "key", "shown"),
    [
        (make_data(valve={"blow_off_pressure": "high"}), "valve.blow_off_pressure", "'high'"),
        (make_data(valve={"blow_off_pressure": True}), "valve.blow_off_pressure", "True"),
        (make_data(valve={"stages": 3.0}), "valve.stages", "3.0"),
        (make_data(valve={"stages": False}), "valve.stages", "False"),
        (make_data(enabled="yes"), "enabled", "'yes'"),
        (make_data(enabled=1), "enabled", "1"),
        (make_data(name=3), "name", "3"),
        (make_data(gas=[1.0]), "gas", "[1.0]"),
        (make_data(bore="0.036"), "bore", "'0.036'"),
        (make_data(bore=[0.036, "x"]), "bore[1]", "'x'"),
        (make_data(stroke_limits=[0.1]), "stroke_limits", "[0.1]"),
        (make_data(seeds=[1, 2.5]), "seeds[1]", "2.5"),
        (make_data(max_time="soon"), "max_time", "'soon'"),
        (make_data(fidelity="fast"), "fidelity", "'fast'"),
    ],
)
def test_wrong_type_names_key_and_value(data: dict[str, object], key: str, shown: str) -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(Damper, data)
    message = str(info.value)
    assert message.startswith(f"{key}:")
    assert shown in message
    assert "expected" in message


def test_bool_is_not_a_float() -> None:
    with pytest.raises(ConfigError, match=r"gas\.pressure: expected a float, got True"):
        from_mapping(Damper, {"gas": {"pressure": True}})


def test_string_is_not_a_float() -> None:
    with pytest.raises(ConfigError, match=r"gas\.pressure: expected a float, got '2\.5e6'"):
        from_mapping(Damper, {"gas": {"pressure": "2.5e6"}})


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_float_is_rejected(bad: float) -> None:
    with pytest.raises(ConfigError, match=r"gas\.pressure: expected a finite float"):
        from_mapping(Damper, {"gas": {"pressure": bad}})


def test_nan_from_yaml_is_rejected(tmp_path: Path) -> None:
    path = write(tmp_path / "c.yaml", "gas:\n  pressure: .nan\n")
    with pytest.raises(ConfigError, match=r"gas\.pressure: expected a finite float, got nan"):
        load_config(Damper, path)


def test_missing_required_key() -> None:
    with pytest.raises(ConfigError, match=r"^gas\.pressure: missing required key"):
        from_mapping(Damper, {"gas": {}})
    with pytest.raises(ConfigError, match=r"^gas: missing required key"):
        from_mapping(Damper, {})


def test_literal_choice_lists_the_choices() -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(Damper, make_data(mode="fast"))
    message = str(info.value)
    assert message.startswith("mode:") and "'fast'" in message
    assert "'full'" in message and "'reduced'" in message


def test_post_init_error_is_wrapped_with_path() -> None:
    with pytest.raises(ConfigError) as info:
        from_mapping(Damper, make_data(valve={"blow_off_pressure": -1.0}))
    message = str(info.value)
    assert message.startswith("valve:")
    assert "blow_off_pressure must be >= 0" in message
    assert isinstance(info.value.__cause__, ValueError)


def test_post_init_error_at_top_level() -> None:
    with pytest.raises(ConfigError, match=r"<top level>: invalid Valve: blow_off_pressure"):
        from_mapping(Valve, {"blow_off_pressure": -2})


def test_config_error_is_a_value_error() -> None:
    assert issubclass(ConfigError, ValueError)


# --------------------------------------------------------------------------- YAML loading
def test_exponent_floats_without_dot_are_floats(tmp_path: Path) -> None:
    path = write(tmp_path / "f.yaml",
                 "a: 1e-3\nb: 5E+6\nc: -2e9\nd: 1.0e3\ne: 2.5e-6\nf: 1_000\ng: 0.5\nh: 1e3x\n")
    data = load_yaml_file(path)
    assert data["a"] == 1e-3 and data["b"] == 5e6 and data["c"] == -2e9 and data["d"] == 1e3
    for key in "abcde":
        assert isinstance(data[key], float), key
    assert data["f"] == 1000 and isinstance(data["f"], int)
    assert data["g"] == 0.5
    assert data["h"] == "1e3x"


def test_only_true_and_false_are_booleans(tmp_path: Path) -> None:
    path = write(tmp_path / "b.yaml", "a: true\nb: False\nc: yes\nd: off\ne: ~\n")
    assert load_yaml_file(path) == {"a": True, "b": False, "c": "yes", "d": "off", "e": None}


def test_duplicate_keys_are_rejected(tmp_path: Path) -> None:
    path = write(tmp_path / "d.yaml", "gas:\n  pressure: 1.0\n  pressure: 2.0\n")
    with pytest.raises(ConfigError, match="duplicate key 'pressure'"):
        load_yaml_file(path)


def test_top_level_must_be_a_mapping(tmp_path: Path) -> None:
    path = write(tmp_path / "l.yaml", "- 1\n- 2\n")
    with pytest.raises(ConfigError, match="top level must be a mapping"):
        load_yaml_file(path)


def test_invalid_yaml_and_missing_file_mention_path(tmp_path: Path) -> None:
    path = write(tmp_path / "bad.yaml", "a: [1, 2\n")
    with pytest.raises(ConfigError, match="bad.yaml: invalid YAML"):
        load_yaml_file(path)
    with pytest.raises(ConfigError, match="nope.yaml: cannot read"):
        load_yaml_file(tmp_path / "nope.yaml")


def test_extends_deep_merges(tmp_path: Path) -> None:
    (tmp_path / "base").mkdir()
    write(tmp_path / "base" / "root.yaml",
          "gas: {pressure: 2.0e6, polytropic_index: 1.3}\nvalve: {stages: 3}\nbore: [0.03, 0.01]\n")
    write(tmp_path / "base" / "mid.yaml",
          "extends: root.yaml\nvalve: {bleed_area: 3e-6}\nname: mid\n")
    leaf = write(tmp_path / "leaf.yaml",
                 "extends: base/mid.yaml\ngas: {pressure: 3e6}\nbore: [0.036]\n")
    data = load_yaml_file(leaf)
    assert "extends" not in data
    assert data == {
        "gas": {"pressure": 3e6, "polytropic_index": 1.3},
        "valve": {"stages": 3, "bleed_area": 3e-6},
        "bore": [0.036],  # lists replace, they do not merge
        "name": "mid",
    }
    cfg = load_config(Damper, leaf)
    assert cfg.gas == Gas(pressure=3e6, polytropic_index=1.3)
    assert cfg.valve == Valve(bleed_area=3e-6, stages=3)


def test_extends_cycle_is_detected(tmp_path: Path) -> None:
    write(tmp_path / "a.yaml", "extends: b.yaml\nname: a\n")
    write(tmp_path / "b.yaml", "extends: a.yaml\nname: b\n")
    with pytest.raises(ConfigError, match="cycle"):
        load_yaml_file(tmp_path / "a.yaml")
    write(tmp_path / "self.yaml", "extends: self.yaml\n")
    with pytest.raises(ConfigError, match="cycle"):
        load_yaml_file(tmp_path / "self.yaml")


def test_extends_must_be_a_file_name(tmp_path: Path) -> None:
    path = write(tmp_path / "e.yaml", "extends: [a.yaml]\n")
    with pytest.raises(ConfigError, match=r"extends: expected a file name"):
        load_yaml_file(path)


def test_load_config_errors_mention_the_file(tmp_path: Path) -> None:
    path = write(tmp_path / "cfg.yaml", "gas: {pressure: 1e6}\nvalve: {stages: two}\n")
    with pytest.raises(ConfigError) as info:
        load_config(Damper, path)
    message = str(info.value)
    assert str(path) in message and "valve.stages" in message and "'two'" in message


# --------------------------------------------------------------------------- overrides
BASE = Damper(gas=Gas(pressure=2.5e6))


def test_string_overrides_are_parsed_as_yaml_scalars() -> None:
    cfg = apply_overrides(BASE, [
        "valve.bleed_area=1e-6",
        "mode=reduced",
        "enabled=false",
        "valve.stages = 4",
        "bore=[0.03, 0.01]",
        "note=a=b",
        "fidelity=reduced",
    ])
    assert cfg.valve.bleed_area == 1e-6 and isinstance(cfg.valve.bleed_area, float)
    assert cfg.mode == "reduced" and cfg.enabled is False and cfg.valve.stages == 4
    assert cfg.bore == (0.03, 0.01) and cfg.note == "a=b" and cfg.fidelity is Fidelity.REDUCED
    assert BASE.valve.stages == 2  # the original is untouched


def test_mapping_overrides() -> None:
    cfg = apply_overrides(BASE, {"gas.pressure": 3e6, "valve": {"stages": 1}, "note": "x"})
    assert cfg.gas.pressure == 3e6
    assert cfg.valve == Valve(stages=1)  # a mapping merges into the section
    assert cfg.note == "x"


def test_override_of_unset_optional_section_starts_from_defaults() -> None:
    cfg = apply_overrides(BASE, ["rebound_valve.stages=1"])
    assert cfg.rebound_valve == Valve(stages=1)


def test_overrides_are_type_checked_and_validated() -> None:
    with pytest.raises(ConfigError, match=r"valve\.stages: expected an int, got 'many'"):
        apply_overrides(BASE, ["valve.stages=many"])
    with pytest.raises(ConfigError, match=r"gas\.pressure: expected a float, got '1e6'"):
        apply_overrides(BASE, {"gas.pressure": "1e6"})  # mapping values are used as given
    with pytest.raises(ConfigError, match=r"mode: expected one of"):
        apply_overrides(BASE, ["mode=fast"])
    with pytest.raises(ConfigError, match=r"valve: invalid Valve: blow_off_pressure"):
        apply_overrides(BASE, ["valve.blow_off_pressure=-1"])


@pytest.mark.parametrize(
    ("override", "named", "valid"),
    [
        ("valve.bleed=1", "valve.bleed", "bleed_area"),
        ("nmae=x", "nmae", "name"),
        ("rebound_valve.bogus=1", "rebound_valve.bogus", "stages"),
    ],
)
def test_unknown_override_key(override: str, named: str, valid: str) -> None:
    with pytest.raises(ConfigError) as info:
        apply_overrides(BASE, [override])
    message = str(info.value)
    assert f"unknown key(s) {named}" in message and valid in message


def test_override_below_a_scalar_is_rejected() -> None:
    expected = r"override gas\.pressure\.x: gas\.pressure is 2500000\.0, not a section"
    with pytest.raises(ConfigError, match=expected):
        apply_overrides(BASE, ["gas.pressure.x=1"])


@pytest.mark.parametrize("bad", ["valve.stages", "=3", ""])
def test_malformed_override_string(bad: str) -> None:
    with pytest.raises(ConfigError, match="expected 'dotted.key=value'"):
        apply_overrides(BASE, [bad])


def test_load_config_with_overrides(tmp_path: Path) -> None:
    path = write(tmp_path / "c.yaml", "gas: {pressure: 1e6}\n")
    cfg = load_config(Damper, path, overrides=["gas.polytropic_index=1.2"])
    assert cfg.gas == Gas(pressure=1e6, polytropic_index=1.2)
    expected = r"c\.yaml \(with overrides\): override gas\.bad: unknown key\(s\) gas\.bad"
    with pytest.raises(ConfigError, match=expected):
        load_config(Damper, path, overrides=["gas.bad=1"])


# --------------------------------------------------------------------------- round trip
def test_round_trip_through_mapping_and_yaml(tmp_path: Path) -> None:
    cfg = from_mapping(Damper, make_data(
        mode="reduced", fidelity="reduced", bore=[0.036, 0.011], seeds=[3],
        max_time=12.5, note="n", rebound_valve={"bleed_area": 4e-7},
    ))
    plain = to_mapping(cfg)
    assert plain["fidelity"] == "reduced" and plain["bore"] == [0.036, 0.011]
    assert plain["valve"] == {"blow_off_pressure": 5e6, "bleed_area": 1e-6, "stages": 2}
    assert from_mapping(Damper, plain) == cfg
    assert from_mapping(Damper, to_mapping(BASE)) == BASE
    path = tmp_path / "out.yaml"
    dump_yaml(cfg, path)
    assert load_config(Damper, path) == cfg
