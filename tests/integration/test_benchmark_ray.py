"""The Ray engine gives the process pool's numbers bit for bit (skipped without Ray; .ci/ray_smoke
runs it in a venv with the `ray` extra)."""

from __future__ import annotations

import os

import pytest

from shockenv.agents.benchmark import FrontSpec, Suite, load_suite, run_benchmark

ray = pytest.importorskip("ray")


def _tiny() -> Suite:
    ci = load_suite("ci")
    return Suite("tiny", tuple(s for s in ci.scenarios if s.kind in ("iso8608", "speed_hump")))


def test_ray_matches_the_pool_bit_for_bit(tmp_path) -> None:
    kw = dict(env_kwargs={"fidelity": "reduced"}, progress=False, front=FrontSpec(3, 2), use_cache=False,
              n_resamples=200)
    pool = run_benchmark(["skyhook", "hybrid"], _tiny(), workers=2, engine="pool", **kw)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        on_ray = run_benchmark(["skyhook", "hybrid"], _tiny(), workers=2, engine="ray", **kw)
    finally:
        ray.shutdown()
    assert on_ray.engine == "ray" and pool.engine == "pool"
    assert on_ray.metrics == pool.metrics  # exact: every metric of every episode
    assert on_ray.front_metrics == pool.front_metrics
    assert on_ray.front_gains == pool.front_gains
    for s in on_ray.traces:
        for c in on_ray.traces[s]:
            for k, v in on_ray.traces[s][c].items():
                assert (v == pool.traces[s][c][k]).all()


@pytest.mark.skipif(not os.environ.get("RAY_SMOKE"), reason="the CLI path on Ray: run by .ci/ray_smoke")
def test_cli_engine_ray(tmp_path) -> None:
    from shockenv.cli import main

    out = tmp_path / "bench"
    assert main(["benchmark", "--suite", "ci", "--split", "test", "--controllers", "skyhook", "--fidelity",
                 "reduced", "--engine", "ray", "--workers", "2", "--no-front", "--quiet", "--out", str(out)]) == 0
    assert (out / "results.json").is_file()
