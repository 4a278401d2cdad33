"""A law's own front (agents/benchmark/law_front.py): the law at a grid of its gains, and every
controller's gain against it at equal tyre load.

Three short ISO roads, the reduced damper, a small passive front and skyhook at three gains; some
seconds.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from shockenv.agents.benchmark import FrontSpec, REFERENCE, run_benchmark, write_results
from shockenv.agents.benchmark.front import FRONT_KEYS, interpolate
from shockenv.agents.benchmark.law_front import LAW_FRONT_GRIDS, LawFrontSpec
from shockenv.agents.benchmark.suite import Suite
from shockenv.agents.controllers import make_controller
from shockenv.agents.evaluate import seed_front_gains
from shockenv.cli import main
from shockenv.scenario import Scenario

SKYHOOK_GRID = LawFrontSpec("skyhook", {"c_sky_nspm": (0.25, 1.0, 4.0)})


def _suite() -> Suite:
    roads = [Scenario(name=f"iso_C_r{k}", split="tuning", kind="iso8608", road_class="C", speed_mps=20.0,
                      road_seed=k, duration_s=2.0) for k in range(3)]
    return Suite("law_front_test", tuple(roads))


@pytest.fixture(scope="module")
def result():
    return run_benchmark([REFERENCE, "skyhook", "hybrid"], _suite(), env_kwargs={"fidelity": "reduced"}, workers=1,
                         progress=False, front=FrontSpec(firmness_points=3, grid_points=2), use_cache=False,
                         n_resamples=200, law_fronts=[SKYHOOK_GRID])


def test_the_grid_is_every_combination_of_the_factors_on_the_tuned_gains() -> None:
    spec = LawFrontSpec("skyhook_preview", {"c_sky_nspm": (0.5, 1.0), "c_ff_nspm": (1.0, 2.0, 3.0)})
    settings = spec.settings()
    tuned = make_controller("skyhook_preview")
    assert len(settings) == 6
    for name, (ctrl, desc) in settings.items():
        assert ctrl.name == name and desc["law"] == "skyhook_preview"
        assert ctrl.c_sky_nspm == pytest.approx(desc["factors"]["c_sky_nspm"] * tuned.c_sky_nspm)
        assert ctrl.c_ff_nspm == pytest.approx(desc["factors"]["c_ff_nspm"] * tuned.c_ff_nspm)
        assert ctrl.preview_lead_s == tuned.preview_lead_s and ctrl.env_overrides == tuned.env_overrides
    ones = [c for c, d in settings.values() if set(d["factors"].values()) == {1.0}]
    assert len(ones) == 1 and ones[0].c_sky_nspm == tuned.c_sky_nspm and ones[0].c_ff_nspm == tuned.c_ff_nspm
    default = LawFrontSpec("skyhook_preview")
    assert default.scales == LAW_FRONT_GRIDS["skyhook_preview"]["scales"] and default.values == {}


@pytest.mark.parametrize("law", sorted(LAW_FRONT_GRIDS))
def test_every_default_grid_holds_the_tuned_law(law) -> None:
    tuned = make_controller(law)
    fields = [f.name for f in dataclasses.fields(tuned) if f.name != "name"]
    same = [c for c, _ in LawFrontSpec(law).settings().values()
            if all(getattr(c, f) == getattr(tuned, f) for f in fields)]  # factor 1: the same float
    assert len(same) == 1


@pytest.mark.parametrize("kwargs, match", [
    (dict(law="skyhook"), "no default grid"),
    (dict(law="skyhook", scales={"c_sky_nspm": (1.0, 1.0)}), "distinct"),
    (dict(law="skyhook", scales={"c_sky_nspm": (-1.0,)}), ">= 0"),
    (dict(law="skyhook", scales={"c_sky_nspm": ()}), "distinct"),
])
def test_a_bad_grid_is_refused(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        LawFrontSpec(**kwargs)


def test_a_gain_that_is_not_the_law_s_is_refused() -> None:
    with pytest.raises(ValueError, match="c_nope"):
        LawFrontSpec("skyhook", {"c_nope": (1.0,)}).settings()
    with pytest.raises(ValueError, match=r"in \[0, 1\]"):
        LawFrontSpec("mixed_sh_add", values={"max_firmness": (0.5, 1.5)}).settings()
    with pytest.raises(ValueError, match="both as scales and as values"):
        LawFrontSpec("skyhook", {"c_sky_nspm": (1.0,)}, {"c_sky_nspm": (2000.0,)})


def test_valued_gains_take_their_values_whatever_the_tuned_one() -> None:
    spec = LawFrontSpec("mixed_sh_add", scales={"alpha_s": (1.0, 2.0)}, values={"min_firmness": (0.0, 0.2)})
    settings = spec.settings()
    tuned = make_controller("mixed_sh_add")
    assert len(settings) == 4
    got = sorted((c.alpha_s / tuned.alpha_s, c.min_firmness) for c, _ in settings.values())
    np.testing.assert_allclose(got, [(1.0, 0.0), (1.0, 0.2), (2.0, 0.0), (2.0, 0.2)], rtol=1e-12)
    assert all(c.max_firmness == tuned.max_firmness for c, _ in settings.values())
    assert "mixed_sh_add.alpha_sx2.min_firmness0.2" in settings


def test_a_law_front_needs_the_passive_front() -> None:
    with pytest.raises(ValueError, match="passive front"):
        run_benchmark(["skyhook"], _suite(), workers=1, progress=False, front=False, law_fronts=["skyhook_preview"])


def test_the_tuned_law_sits_on_or_behind_its_own_front(result) -> None:
    lf = result.law_fronts["tuning"]["skyhook"]
    assert sorted(lf["settings"]) == sorted(result.law_front_settings["skyhook"]) and len(lf["settings"]) == 3
    tuned = "skyhook.c_sky_nspmx1"
    # the grid's factor-1 setting is the line-up's skyhook, road by road (the same episodes)
    for s in lf["scenarios"]:
        kept = result.law_front_metrics["skyhook"][tuned][s]
        assert set(kept) == set(FRONT_KEYS) and kept == {k: result.metrics["skyhook"][s][k] for k in FRONT_KEYS}
    gain = lf["gains"]["skyhook"]["aw_gain_pts"]
    assert gain["mean"] <= 1e-9
    if tuned in lf["front"]:
        assert gain["mean"] == pytest.approx(0.0, abs=1e-9)


def test_a_gain_against_the_law_front_is_its_a_w_at_the_controller_s_tyre_load(result) -> None:
    lf = result.law_fronts["tuning"]["skyhook"]
    fx, fy = np.array(lf["front_aw_pct"]), np.array(lf["front_tyre_pct"])
    ref = result.metrics[REFERENCE]
    for c in result.controllers:
        x = np.mean([100 * result.metrics[c][s]["wk_rms_mps2"] / ref[s]["wk_rms_mps2"] for s in lf["scenarios"]])
        y = np.mean([100 * result.metrics[c][s]["tyre_load_rms_rel"] / ref[s]["tyre_load_rms_rel"]
                     for s in lf["scenarios"]])
        g = lf["gains"][c]["aw_gain_pts"]
        assert g["mean"] == pytest.approx(interpolate(fx, fy, at_y=y) - x, abs=1e-9)
        assert g["ci_lo"] <= g["mean"] + 1e-9 <= g["ci_hi"] + 2e-9
        assert g["compared"]["clamped"] == (y < fy.min() or y > fy.max())


def test_a_family_is_measured_against_the_law_front_too(result) -> None:
    fam = seed_front_gains(result, ["skyhook", "hybrid"], "tuning")
    lf = result.law_fronts["tuning"]["skyhook"]["gains"]
    got = fam["law_fronts"]["skyhook"]
    assert got["per_run_aw_gain_pts"] == {c: lf[c]["aw_gain_pts"]["mean"] for c in ("skyhook", "hybrid")}
    assert got["aw_gain_pts"]["mean"] == pytest.approx(np.mean(list(got["per_run_aw_gain_pts"].values())), abs=1e-12)


def test_results_and_summary_carry_the_law_front(result, tmp_path) -> None:
    write_results(result, tmp_path / "out")
    doc = json.loads((tmp_path / "out" / "results.json").read_text())
    assert set(doc["law_fronts"]["tuning"]["skyhook"]["gains"]) == set(result.controllers)
    assert set(doc["law_front_metrics"]["skyhook"]) == set(result.law_front_settings["skyhook"])
    text = (tmp_path / "out" / "summary.md").read_text()
    assert "vs the front of `skyhook`" in text and "c_sky_nspm x 0.25/1/4" in text


def test_cli_refuses_a_law_front_without_the_passive_front(capsys) -> None:
    assert main(["benchmark", "--suite", "ci", "--no-front", "--law-front", "skyhook_preview", "--quiet"]) == 2
    assert "--law-front" in capsys.readouterr().err
    assert main(["benchmark", "--suite", "ci", "--law-front", "nope", "--quiet"]) == 2


def test_building_the_cli_parser_does_not_import_the_benchmark() -> None:
    """``--law-front`` checks its law when given: every ``shockenv`` command builds the parser, and
    ``shockenv dyno`` should not pay for importing the benchmark package."""
    import subprocess
    import sys

    code = ("import sys, shockenv.cli; shockenv.cli.build_parser(); "
            "print(any(m.startswith('shockenv.agents') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
