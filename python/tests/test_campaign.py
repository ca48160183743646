"""Campaign shards merged into the single-process report, case for case: in this process (any
sharding), and on a local Ray instance (ray.init(num_cpus=2)); the merged campaign's files
(report.json, report.md, convergence.svg, cases/) are those of `ava campaign --out`."""

import math
import os
import pathlib
import subprocess

import pytest

import ava_control as ava
from ava_control.campaign import merge, run_local, same_report, shard_ranges, write

ROOT = pathlib.Path(__file__).resolve().parents[2]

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
    with pytest.raises(ava.CampaignError, match="gap"):
        merge([a, c])
    with pytest.raises(ava.CampaignError, match="overlap"):
        merge([a, run_local(FAMILY, seed=SEED, first=1, cases=2, budget=BUDGET)])
    b = run_local(FAMILY, seed=SEED + 1, first=2, cases=2, budget=BUDGET)
    with pytest.raises(ava.CampaignError, match="seed"):
        merge([a, b])
    with pytest.raises(ava.CampaignError, match="no shard"):
        merge([])
    broken = dict(a)
    broken["obligations"] = [dict(o, id="no-such-id") for o in a["obligations"]]
    with pytest.raises(ava.CampaignError, match="unknown obligation ID"):
        merge([broken])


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


def files(out):
    """The files of an output folder, its own path written DIR, report.md's wall-time line and
    report.json's elapsed dropped (the only fields a merge changes)."""
    got = {}
    for p in sorted(pathlib.Path(out).rglob("*")):
        if p.is_file():
            text = p.read_text().replace(str(out), "DIR")
            got[str(p.relative_to(out))] = [l for l in text.splitlines()
                                            if not l.startswith("- wall time:")
                                            and '"elapsed"' not in l]
    return got


def test_non_finite_margins_are_floats_and_survive_a_merge():
    # A wrong loop is not reachable from Python; an obligation no case judged is: a report
    # of one case whose obligations hold keeps finite margins, so the non-finite ones are put
    # in by hand, as a diverging loop would write them.
    a = run_local(FAMILY, seed=SEED, first=0, cases=1, budget=BUDGET)
    b = run_local(FAMILY, seed=SEED, first=1, cases=1, budget=BUDGET)
    a["obligations"][0]["worst_margin"] = -math.inf
    b["obligations"][1]["worst_margin"] = math.inf
    a["obligations"][1]["worst_margin"] = math.inf
    m = merge([b, a])
    assert m["obligations"][0]["worst_margin"] == -math.inf
    assert m["obligations"][0]["worst_case"] == a["obligations"][0]["worst_case"]
    assert m["obligations"][1]["worst_margin"] == math.inf


def test_merged_shards_write_the_files_of_one_run(whole, tmp_path):
    parts = [run_local(FAMILY, seed=SEED, first=lo, cases=n, budget=BUDGET)
             for lo, n in shard_ranges(0, CASES, 5)]
    write(merge(parts), FAMILY, tmp_path / "merged")
    write(whole, FAMILY, tmp_path / "whole")
    merged, single = files(tmp_path / "merged"), files(tmp_path / "whole")
    assert {"report.json", "report.md", "convergence.svg"} <= set(single)
    assert merged == single
    with pytest.raises(ava.CampaignError, match="another campaign"):
        write(whole, {"kind": "trees", "dof_min": 1, "dof_max": 2}, tmp_path / "wrong")
    with pytest.raises(OSError, match="no ava run wrote"):
        (tmp_path / "foreign").mkdir()
        (tmp_path / "foreign" / "notes.txt").write_text("mine")
        write(whole, FAMILY, tmp_path / "foreign")


def test_merged_files_equal_those_of_the_ava_binary(whole, tmp_path):
    # The binary `cargo test --release` builds; .ci/run runs pytest after it.
    ava_bin = ROOT / "target" / "release" / "ava"
    if not ava_bin.exists():
        pytest.skip(f"{ava_bin} not built (cargo build --release)")
    subprocess.run([str(ava_bin), "campaign", "--cases", str(CASES), "--seed", str(SEED),
                    "--dof-max", "3", "--max-condition", "100", "--budget", str(BUDGET),
                    "--quiet", "--out", str(tmp_path / "cli")],
                   check=True, capture_output=True)
    write(whole, FAMILY, tmp_path / "python")
    assert files(tmp_path / "python") == files(tmp_path / "cli")


def test_ray_shards_merge_into_the_whole_report(whole, tmp_path):
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    ray = pytest.importorskip("ray")
    from ava_control.campaign import run_on_ray

    ray.init(num_cpus=2, include_dashboard=False, ignore_reinit_error=True,
             log_to_driver=False)
    try:
        merged = run_on_ray(FAMILY, seed=SEED, cases=CASES, shards=8, budget=BUDGET,
                            out=tmp_path / "ray")
    finally:
        ray.shutdown()
    assert merged["cases"] == CASES
    assert same_report(merged, whole) == []
    write(whole, FAMILY, tmp_path / "whole")
    assert files(tmp_path / "ray") == files(tmp_path / "whole")
