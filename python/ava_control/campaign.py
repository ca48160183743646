"""Monte Carlo campaigns in shards: on Ray (a local instance or a cluster), or any other way of
running :func:`ava_control.campaign_run` on consecutive ranges of one seed, merged by
:func:`merge` into the report a single process gives, and written by :func:`write` into the
same files as ``ava campaign --out DIR``.

The crate draws case ``i`` of a campaign from ``(seed, i)`` alone, so shards
``first..first+n`` of one seed together are exactly the whole campaign. :func:`merge` is the
crate's ``CampaignReport::merge``, the fold its own threads are reduced with (counts added, the
first of equal worst margins kept, convergence times concatenated in case order, at most
``MAX_FLAGGED`` flagged cases kept whole); only ``elapsed`` (wall time) differs: the merged
report's is the sum of the shards'. Non-finite margins are Python floats (``-inf`` for a
diverging loop, ``inf`` for an obligation no case judged).

Ray::

    import os; os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    import ray
    ray.init(num_cpus=2, include_dashboard=False)      # or ray.init(address="auto")
    family = {"kind": "constant", "dof_min": 1, "dof_max": 3, "max_condition": 100.0}
    report = run_on_ray(family, seed=1, cases=10_000, shards=64, out="campaign-1")
"""

from __future__ import annotations

import json
from os import PathLike
from typing import Any, Iterable, Mapping, Optional, Union

from ._native import campaign_merge, campaign_run, campaign_write

__all__ = ["MAX_FLAGGED", "shard_ranges", "merge", "write", "run_on_ray", "run_local",
           "same_report"]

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


def merge(reports: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """The report of the whole campaign from its shards' reports (any order; they must be of
    one family, seed and budget, and cover consecutive ranges without gap or overlap, else
    :class:`ava_control.CampaignError`)."""
    return campaign_merge(list(reports))


def write(report: Mapping[str, Any], family: Mapping[str, Any],
          out: Union[str, PathLike[str]], *, force: bool = False) -> None:
    """Writes ``report.json``, ``report.md``, ``convergence.svg`` and
    ``cases/case-INDEX.toml`` (replayable with ``ava campaign --replay``) into ``out``, the
    files ``ava campaign --out`` writes; ``family`` is the campaign's."""
    campaign_write(dict(report), dict(family), out, force=force)


def same_report(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[str]:
    """The keys where two reports differ, ``elapsed`` aside (empty: the same report). Values
    are compared through their JSON text, so that a NaN equals a NaN."""
    keys = (set(a) | set(b)) - {"elapsed"}

    def text(x):
        return json.dumps(x, sort_keys=True)

    return sorted(k for k in keys if text(a.get(k)) != text(b.get(k)))


def run_on_ray(
    family: Mapping[str, Any],
    *,
    seed: int,
    cases: int,
    first: int = 0,
    shards: Optional[int] = None,
    budget: Optional[float] = None,
    threads_per_task: int = 1,
    out: Optional[Union[str, PathLike[str]]] = None,
    force: bool = False,
) -> dict[str, Any]:
    """Runs the campaign as ``shards`` Ray tasks (default: twice the cluster's CPUs), one CPU
    and ``threads_per_task`` rayon threads each, and merges their reports; with ``out``, also
    writes the campaign's files there (:func:`write`). Needs ``ray.init`` first (a local
    instance, or ``ray.init(address=...)`` to join a cluster whose workers have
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
    report = merge(ray.get(refs))
    if out is not None:
        write(report, fam, out, force=force)
    return report


def run_local(family, *, seed, cases, first=0, budget=None) -> dict[str, Any]:
    """The same campaign in this process (the crate's rayon pool)."""
    return campaign_run(dict(family), seed=seed, first=first, cases=cases, budget=budget)
