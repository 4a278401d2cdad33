"""The shipped suites' splits (configs/benchmark/, written by scripts/make_suites.py): independent
roads per split, no road seed shared between splits, >= 20 test roads per ISO cell in full."""

from __future__ import annotations

import importlib.util
from collections import Counter
from pathlib import Path

import pytest

from shockenv.agents.benchmark import load_suite
from shockenv.scenario import SPLITS, Scenario

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", ["full", "quick", "ci"])
def test_splits_share_no_road_seed(name: str) -> None:
    seeds = load_suite(name).road_seeds()
    for a in seeds:
        for b in seeds:
            if a < b:
                assert not seeds[a] & seeds[b], (name, a, b, sorted(seeds[a] & seeds[b])[:5])


def test_every_iso_road_of_full_is_its_own() -> None:
    """No two ISO scenarios drive the same road shape (same seed at another class or speed)."""
    full = load_suite("full")
    seeds = Counter(s.road_seed for s in full.scenarios if s.kind == "iso8608")
    assert max(seeds.values()) == 1


def test_full_has_three_splits_and_twenty_test_roads_per_cell() -> None:
    full = load_suite("full")
    assert full.splits == SPLITS == ("tuning", "validation", "test")
    cells = Counter((s.split, s.road_class, s.speed_mps) for s in full.scenarios if s.kind == "iso8608")
    for c in "ABCD":
        for v in (10.0, 20.0, 30.0):
            assert cells[("test", c, v)] >= 20
            assert cells[("validation", c, v)] >= 2 and cells[("tuning", c, v)] >= 2
    for split in SPLITS:
        events = [s for s in full.scenarios if s.split == split and s.kind in ("speed_hump", "pothole", "step")]
        assert {s.kind for s in events} == {"speed_hump", "pothole", "step"}
    test_events = [s for s in full.scenarios if s.split == "test" and s.kind in ("speed_hump", "pothole", "step")]
    for kind in ("speed_hump", "pothole", "step"):  # varied geometry and speed
        group = [s for s in test_events if s.kind == kind]
        assert len({s.speed_mps for s in group}) == len(group) >= 3
        geometry = [(s.height_m, s.depth_m, s.length_m) for s in group]
        assert len(set(geometry)) == len(group)


def test_quick_is_a_subset_of_full_test() -> None:
    full, quick = load_suite("full"), load_suite("quick")
    for s in quick.scenarios:
        assert s.split == "test" and full[s.name] == s
    assert sum(s.kind == "iso8608" for s in quick.scenarios) >= 20


def test_the_files_are_what_the_generator_writes() -> None:
    spec = importlib.util.spec_from_file_location("_make_suites", ROOT / "scripts" / "make_suites.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--check"]) == 0


def test_the_old_split_name_is_refused_with_a_pointer() -> None:
    with pytest.raises(ValueError, match="split = 'heldout'.*'validation'.*'test'"):
        Scenario(name="r", split="heldout", road_class="C", road_seed=1, speed_mps=20.0)
