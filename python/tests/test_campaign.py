"""Campaign shards merged into the single-process report, case for case: in this process (any
sharding), and on a local Ray instance (ray.init(num_cpus=2))."""

import os

import pytest

import ava_control as ava
from ava_control.campaign import merge, run_local, same_report, shard_ranges

FAMILY = {"kind": "constant", "dof_min": 1, "dof_max": 3, "max_condition": 100.0}
SEED = 2026
CASES = int(os.environ.get("AVA_RAY_CASES", "300"))
BUDGET = 20.0


@pytest.fixture(scope="module")
def whole():
    return run_local(FAMILY, seed=SEED, cases=CASES, budget=BUDGET)


def test_shard_ranges_cover_exactly():
    r = shard_ranges(5, 103, 7)
    assert r[0][0] == 5 and sum(n for _, n in r) == 103
    assert all(a + n == b for (a, n), (b, _) in zip(r, r[1:]))
    assert shard_ranges(0, 2, 5) == [(0, 1), (1, 1)]
    with pytest.raises(ValueError):
        shard_ranges(0, 0, 1)


def test_whole_report_is_plausible(whole):
    assert whole["cases"] == CASES
    assert whole["passed"] + whole["failed"] + whole["inconclusive"] == CASES
    assert whole["seed"] == SEED and whole["first"] == 0
    assert len(whole["obligations"]) > 0


def test_local_shards_merge_into_the_whole_report(whole):
    parts = [run_local(FAMILY, seed=SEED, first=lo, cases=n, budget=BUDGET)
             for lo, n in shard_ranges(0, CASES, 7)]
    merged = merge(reversed(parts))  # any order
    assert same_report(merged, whole) == []


def test_merge_refuses_gaps_and_mixed_seeds():
    a = run_local(FAMILY, seed=SEED, first=0, cases=2, budget=BUDGET)
    c = run_local(FAMILY, seed=SEED, first=3, cases=2, budget=BUDGET)
    with pytest.raises(ValueError, match="consecutive"):
        merge([a, c])
    b = run_local(FAMILY, seed=SEED + 1, first=2, cases=2, budget=BUDGET)
    with pytest.raises(ValueError, match="seed"):
        merge([a, b])


def test_a_changed_case_is_seen(whole):
    # same_report is not vacuous: one changed convergence time is a difference.
    other = dict(whole)
    other["convergence_times"] = list(whole["convergence_times"])
    other["convergence_times"][0] += 1e-12
    assert same_report(other, whole) == ["convergence_times"]


def test_campaign_errors():
    with pytest.raises(ava.CampaignError):
        ava.campaign_run(FAMILY, seed=1, cases=0)
    with pytest.raises(ava.CampaignError):
        ava.campaign_run({"kind": "trees", "dof_min": 0, "dof_max": 2}, seed=1, cases=1)
    with pytest.raises(ava.SpecError):
        ava.campaign_run({"kind": "spheres"}, seed=1, cases=1)
    with pytest.raises(ava.CampaignError):
        ava.campaign_run(FAMILY, seed=1, cases=1, budget=-1.0)


def test_ray_shards_merge_into_the_whole_report(whole):
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    ray = pytest.importorskip("ray")
    from ava_control.campaign import run_on_ray

    ray.init(num_cpus=2, include_dashboard=False, ignore_reinit_error=True,
             log_to_driver=False)
    try:
        merged = run_on_ray(FAMILY, seed=SEED, cases=CASES, shards=8, budget=BUDGET)
    finally:
        ray.shutdown()
    assert merged["cases"] == CASES
    assert same_report(merged, whole) == []
