#!/usr/bin/env python3
"""Strong-scaling model of a simulated tuning job on W rollout workers.

What tuning/tune_job.cpp does (shared_pool.h): the terrains' runs are
searched at once, their batches merged into one pool run per round; the
references' fresh-seed rollouts (TC, AC10, AC15, AC20: no search needed)
fill each round's idle workers up to a multiple of W. A round of k rollouts
takes ceil(k / W) rollout times plus k per-task overheads / W; every
iteration adds the searches' serial time (one Ipopt solve per terrain, taken
in turn). Rounds, per job:

    TC baseline        T x S                    (before the search)
    first design       T x (1 + 2n) x S
    iterations         ceil((E - 1 - 2n) / P) rounds of T x P x S
    tuned, fresh       T x F                    (+ what is left of the 4 x T x F references)

    T(W) = sum over rounds [ceil(k / W) t_rollout + k t_task / W] + iterations x T x t_search

Measured inputs (BENCHMARKS.md "tuning on MPI"): t_rollout = 6.8 s, the CPU
time of one 200-stride walker rollout (the worker rank of
bench/paper_scale_mpi_scaling.sh at W = 1: 380 s for 56 rollouts), t_task =
1 ms (bench/tuning_mpi_pool_bench), t_search = 8 ms (BM_TrustRegion40Evaluations).

  bench/tune_scaling_model.py [--t-rollout 6.8] [--t-task 0.001] [--t-search 0.008]
"""
import argparse
import math


def wall(w, *, terrains, evaluations, p, seeds, fresh, n, t_rollout, t_task, t_search):
    design = 1 + 2 * n
    iterations = math.ceil(max(0, evaluations - design) / p)
    rounds = [terrains * seeds, terrains * design * seeds] + [terrains * p * seeds] * iterations
    filler = 4 * terrains * fresh
    total = 0.0
    for k in rounds:
        take = min(filler, math.ceil(k / w) * w - k)
        filler -= take
        total += math.ceil((k + take) / w) * t_rollout + (k + take) * t_task / w
    k = terrains * fresh + filler
    total += math.ceil(k / w) * t_rollout + k * t_task / w
    return total + iterations * terrains * t_search, len(rounds) + 1


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--t-rollout", type=float, default=6.8)
    a.add_argument("--t-task", type=float, default=0.001)
    a.add_argument("--t-search", type=float, default=0.008)
    o = a.parse_args()
    jobs = {
        "paper-scale as examples/tune_simulated.toml (E=30, P=2, S=2, F=3)":
            dict(terrains=2, evaluations=30, p=2, seeds=2, fresh=3, n=3),
        "paper-scale sized for 64 workers (E=30, P=8, S=2, F=16)":
            dict(terrains=2, evaluations=30, p=8, seeds=2, fresh=16, n=3),
        "8 seeds per evaluation (E=31, P=8, S=8, F=16)":
            dict(terrains=2, evaluations=31, p=8, seeds=8, fresh=16, n=3),
    }
    widths = (1, 2, 8, 64, 256)
    print("| job | " + " | ".join(f"W={w}" for w in widths) + " | sequential rounds |")
    print("|---|" + "---:|" * (len(widths) + 1))
    for name, j in jobs.items():
        cells = [wall(w, **j, t_rollout=o.t_rollout, t_task=o.t_task, t_search=o.t_search)
                 for w in widths]
        print(f"| {name} | " + " | ".join(f"{c[0]:.0f} s" for c in cells) + f" | {cells[0][1]} |")


if __name__ == "__main__":
    main()
