"""Monte Carlo campaigns in shards: on Ray (a local instance or a cluster), or any other way of
running :func:`ava_control.campaign_run` on consecutive ranges of one seed, merged by
:func:`merge` into the report a single process gives.

The crate draws case ``i`` of a campaign from ``(seed, i)`` alone, so shards
``first..first+n`` of one seed together are exactly the whole campaign; :func:`merge` folds
their reports in index order exactly as the crate's own parallel reduction does (counts added,
the first of equal worst margins kept, convergence times concatenated in case order, at most
``MAX_FLAGGED`` flagged cases kept whole). Only ``elapsed`` (wall time) differs: the merged
report's is the sum of the shards'.

Ray::

    import os; os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    import ray
    ray.init(num_cpus=2, include_dashboard=False)      # or ray.init(address="ray://head:10001")
    report = run_on_ray({"kind": "constant", "dof_min": 1, "dof_max": 3,
                         "max_condition": 100.0}, seed=1, cases=10_000, shards=64)
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping, Optional

from ._native import campaign_run

__all__ = ["MAX_FLAGGED", "shard_ranges", "merge", "run_on_ray", "same_report"]

MAX_FLAGGED = 1000
"""The most flagged cases a report keeps whole (the crate's ``campaign::MAX_FLAGGED``)."""


def shard_ranges(first: int, cases: int, shards: int) -> list[tuple[int, int]]:
    """``shards`` consecutive (first, cases) ranges covering ``first..first+cases``, sizes
    differing by at most one (empty shards dropped)."""
    if cases < 1 or shards < 1:
        raise ValueError("need cases >= 1 and shards >= 1")
    base, extra = divmod(cases, shards)
    out, start = [], first
    for i in range(shards):
        n = base + (1 if i < extra else 0)
        if n:
            out.append((start, n))
            start += n
    return out


def _margin(x):
    # serde_json writes the crate's +inf (no case seen) and NaN as null.
    return math.inf if x is None else x


def merge(reports: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """The report of the whole campaign from its shards' reports (any order; they must be of
    one family, seed and budget, and cover consecutive ranges without gap or overlap)."""
    parts = sorted(reports, key=lambda r: r["first"])
    if not parts:
        raise ValueError("no reports to merge")
    head = parts[0]
    for r in parts[1:]:
        for key in ("family", "seed", "budget"):
            if r[key] != head[key]:
                raise ValueError(f"shards differ in {key}: {head[key]!r} and {r[key]!r}")
    for a, b in zip(parts, parts[1:]):
        if a["first"] + a["cases"] != b["first"]:
            raise ValueError(
                f"shards are not consecutive: {a['first']}+{a['cases']} then {b['first']}")
    merged = {k: v for k, v in head.items()}
    merged["obligations"] = [dict(o) for o in head["obligations"]]
    merged["convergence_times"] = list(head["convergence_times"])
    merged["horizon_use"] = list(head["horizon_use"])
    merged["flagged"] = list(head["flagged"])
    for r in parts[1:]:
        for a, b in zip(merged["obligations"], r["obligations"]):
            if a["id"] != b["id"]:
                raise ValueError(f"obligations differ: {a['id']} and {b['id']}")
            a["failures"] += b["failures"]
            a["inconclusive"] += b["inconclusive"]
            if _margin(b["worst_margin"]) < _margin(a["worst_margin"]):
                a["worst_margin"] = b["worst_margin"]
                a["worst_case"] = b["worst_case"]
                a["worst_detail"] = b["worst_detail"]
        for key in ("cases", "passed", "failed", "inconclusive", "flagged_total"):
            merged[key] += r[key]
        merged["convergence_times"] += r["convergence_times"]
        merged["horizon_use"] += r["horizon_use"]
        room = MAX_FLAGGED - min(len(merged["flagged"]), MAX_FLAGGED)
        merged["flagged"] += r["flagged"][:room]
        merged["elapsed"] += r["elapsed"]
    return merged


def same_report(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[str]:
    """The keys where two reports differ, ``elapsed`` aside (empty: the same report)."""
    keys = (set(a) | set(b)) - {"elapsed"}
    return sorted(k for k in keys if a.get(k) != b.get(k))


def run_on_ray(
    family: Mapping[str, Any],
    *,
    seed: int,
    cases: int,
    first: int = 0,
    shards: Optional[int] = None,
    budget: Optional[float] = None,
    threads_per_task: int = 1,
) -> dict[str, Any]:
    """Runs the campaign as ``shards`` Ray tasks (default: twice the cluster's CPUs), one CPU
    and ``threads_per_task`` rayon threads each, and merges their reports. Needs ``ray.init``
    first (a local instance, or ``ray.init(address=...)`` to join a cluster whose workers have
    ``ava_control`` installed)."""
    import ray

    if shards is None:
        shards = max(1, 2 * int(ray.cluster_resources().get("CPU", 1)))
    fam = dict(family)

    @ray.remote(num_cpus=1,
                runtime_env={"env_vars": {"RAYON_NUM_THREADS": str(threads_per_task)}})
    def shard(lo: int, n: int) -> dict:
        from ava_control import campaign_run as run

        return run(fam, seed=seed, first=lo, cases=n, budget=budget)

    refs = [shard.remote(lo, n) for lo, n in shard_ranges(first, cases, shards)]
    return merge(ray.get(refs))


def run_local(family, *, seed, cases, first=0, budget=None) -> dict[str, Any]:
    """The same campaign in this process (the crate's rayon pool)."""
    return campaign_run(dict(family), seed=seed, first=first, cases=cases, budget=budget)
