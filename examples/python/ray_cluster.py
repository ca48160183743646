"""A campaign on a running Ray cluster, merged and written as `ava campaign --out` writes it,
then compared with the same campaign in this process.

    ray start --head --num-cpus=2 --include-dashboard=false --disable-usage-stats
    RAY_USAGE_STATS_ENABLED=0 python examples/python/ray_cluster.py auto ray-campaign
    ray stop

The first argument is the address for ``ray.init`` (``auto``, ``HEAD:6379``); the second the
output folder.
"""

import sys
import time

import ray

from ava_control.campaign import run_local, run_on_ray, same_report

FAMILY = {"kind": "constant", "dof_min": 1, "dof_max": 3, "max_condition": 100.0}
CASES, SEED, BUDGET = 200, 2026, 20.0

address, out = sys.argv[1], sys.argv[2]
ray.init(address=address, log_to_driver=False)
print("cluster:", ray.cluster_resources().get("CPU"), "CPUs")
start = time.time()
merged = run_on_ray(FAMILY, seed=SEED, cases=CASES, shards=8, budget=BUDGET, out=out,
                    force=True)
print(f"{CASES} cases on Ray: {time.time() - start:.1f} s of wall time, "
      f"{merged['elapsed']:.1f} s of shard time; files in {out}")
ray.shutdown()
diff = same_report(merged, run_local(FAMILY, seed=SEED, cases=CASES, budget=BUDGET))
print("the single-process report:", "the same" if not diff else f"differs in {diff}")
sys.exit(1 if diff else 0)
