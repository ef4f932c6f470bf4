#!/usr/bin/env python3
"""Strong-scaling model of a simulated tuning job on W MPI workers.

Each run (terrain) is sequential batches; a batch of k rollouts on W workers
takes ceil(k / W) rollout times plus k per-task overheads / W, and the
search adds its serial time per iteration:

    T(W) = terrains * ( sum_b [ ceil(k_b / W) * t_rollout + k_b * t_task / W ]
                        + iterations * t_search )

batches: the TC baseline (S rollouts), the first design (15 points x S),
ceil((E - 15) / P) iterations of P x S, the fresh-seed stage (5 settings x F).
Measured inputs (BENCHMARKS.md "tuning on MPI"): t_rollout from the paper-
scale job (704 s for 2 x (2 + 30 x 2 + 5 x 3) = 154 rollouts on 2 threads:
9.1 s each), t_task
from bench/tuning_mpi_pool_bench, t_search from BM_TrustRegion40Evaluations (212 ms for 40 evaluations, ~25 iterations).

  bench/tune_scaling_model.py [--t-rollout 9.1] [--t-task 0.001] [--t-search 0.008]
"""
import argparse
import math


def wall(w, *, terrains, evaluations, p, seeds, fresh, t_rollout, t_task, t_search, design=15):
    iterations = math.ceil(max(0, evaluations - design) / p)
    batches = [seeds, design * seeds] + [p * seeds] * iterations + [5 * fresh]
    per_run = sum(math.ceil(k / w) * t_rollout + k * t_task / w for k in batches)
    return terrains * (per_run + iterations * t_search)


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--t-rollout", type=float, default=9.1)
    a.add_argument("--t-task", type=float, default=0.001)
    a.add_argument("--t-search", type=float, default=0.008)
    o = a.parse_args()
    jobs = {
        "paper-scale (E=30, P=2, S=2, F=3)": dict(terrains=2, evaluations=30, p=2, seeds=2, fresh=3),
        "cluster (E=31, P=8, S=8, F=16)": dict(terrains=2, evaluations=31, p=8, seeds=8, fresh=16),
    }
    print("| job | W=1 | W=2 | W=8 | W=64 | W=256 |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, j in jobs.items():
        cells = [wall(w, **j, t_rollout=o.t_rollout, t_task=o.t_task, t_search=o.t_search)
                 for w in (1, 2, 8, 64, 256)]
        print(f"| {name} | " + " | ".join(f"{c:.0f} s" for c in cells) + " |")


if __name__ == "__main__":
    main()
