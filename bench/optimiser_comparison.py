#!/usr/bin/python3
"""The tuning search against NLopt and CMA-ES at equal rollout budgets.

Runs bench/tuning_optimiser_comparison_bench (the search and NLopt's
BOBYQA, COBYLA, SBPLX, CRS2) and CMA-ES (Debian python3-cmaes) through that
program's `serve` line protocol, so that CMA-ES sees the same cost, bounds,
start, common random numbers and rollout budget. Prints the table and, with
--write, replaces the block between the optimiser-comparison markers in
BENCHMARKS.md.

  bench/optimiser_comparison.py --build build [--streams 20] [--jobs 2] [--rows R.jsonl]
      [--peers-from R.jsonl] [--write BENCHMARKS.md]
"""
import argparse
import concurrent.futures
import json
import subprocess
import sys

import numpy as np
from cmaes import CMA
from scipy.stats import wilcoxon

PROBLEMS = ["valley2", "bowl3", "bound3", "cliff3", "valley5"]
PEERS = ["bobyqa", "cobyla", "sbplx", "crs2", "cmaes"]
BEGIN = "<!-- optimiser-comparison:begin -->"
END = "<!-- optimiser-comparison:end -->"


def run_cmaes(exe, problem, noise, stream, budget, extra):
    """One CMA-ES run through `serve`: σ0 = 0.25 of the range (the search's
    initial radius), default population; the answer is the distribution's
    mean after the last complete generation (a partial one cannot be told)."""
    p = subprocess.Popen([exe, "serve", problem, noise, str(stream), str(budget)] + extra,
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    head = json.loads(p.stdout.readline())
    n = head["n"]
    opt = CMA(mean=np.array(head["start"], dtype=float), sigma=0.25,
              bounds=np.array([[0.0, 1.0]] * n), seed=stream + 1)
    used = 0

    def ask(verb, u):
        p.stdin.write(verb + " " + " ".join(repr(float(v)) for v in u) + "\n")
        p.stdin.flush()
        return p.stdout.readline()

    evaluations = head["evaluations"]  # budget / seeds per evaluation (the protocol)
    while used + opt.population_size <= evaluations:
        sols = []
        for _ in range(opt.population_size):
            u = opt.ask()
            sols.append((u, float(ask("eval", u))))
            used += 1
        opt.tell(sols)
    line = json.loads(ask("final", np.clip(opt._mean, 0.0, 1.0)))  # no public accessor in 0.9
    p.wait()
    return line


def collect(args):
    if args.peers_from:
        # The peers' runs do not depend on the search: reuse them, run the search only.
        with open(args.peers_from) as f:
            peers = [json.loads(line) for line in f]
        budgets = {int(b) for b in args.budgets.split(",")}
        noises = set(args.noise.split(","))
        peers = [r for r in peers if r["optimiser"] != "trust_region" and r["stream"] < args.streams
                 and r["budget"] in budgets and r["noise"] in noises
                 and r.get("seed_key") == args.seed_key]
        if "smooth" in noises and not any(r["optimiser"] == "floor" for r in peers):
            peers += run_search(args, "floor", "smooth")
        if args.search_from:
            with open(args.search_from) as f:
                return peers + [json.loads(line) for line in f]
        return peers + run_search(args)
    exe = f"{args.build}/bench/tuning_optimiser_comparison_bench"
    extra = ["--sd", str(args.sd), "--correlation", str(args.correlation), "--seed-key", str(args.seed_key)]
    common = ["--streams", str(args.streams), "--budgets", args.budgets, "--noise", args.noise] + extra
    procs = [subprocess.Popen([exe, "run", "--shard", f"{i}/{args.jobs}"] + common,
                              stdout=subprocess.PIPE, text=True) for i in range(args.jobs)]
    rows = []
    cma_jobs = [(pr, nz, s, int(b)) for pr in PROBLEMS for nz in args.noise.split(",")
                for b in args.budgets.split(",") for s in range(args.streams)]
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        futures = [pool.submit(run_cmaes, exe, *j, extra) for j in cma_jobs]
        for p in procs:
            rows += [json.loads(line) for line in p.stdout]
            if p.wait() != 0:
                sys.exit(f"{exe} failed")
        rows += [f.result() for f in futures]
    if "smooth" in args.noise.split(","):
        rows += run_search(args, "floor", "smooth")
    return rows


def run_search(args, optimiser="trust_region", noise=None):
    """The bench program's runs of one optimiser (the search, or the noise
    floor of smooth noise), sharded over --jobs processes."""
    exe = f"{args.build}/bench/tuning_optimiser_comparison_bench"
    common = ["--streams", str(args.streams), "--budgets", args.budgets, "--noise", noise or args.noise,
              "--sd", str(args.sd), "--correlation", str(args.correlation), "--seed-key", str(args.seed_key),
              "--optimisers", optimiser]
    procs = [subprocess.Popen([exe, "run", "--shard", f"{i}/{args.jobs}"] + common,
                              stdout=subprocess.PIPE, text=True) for i in range(args.jobs)]
    rows = []
    for p in procs:
        rows += [json.loads(line) for line in p.stdout]
        if p.wait() != 0:
            sys.exit(f"{exe} failed")
    return rows


def table(rows, args):
    by = {}
    for r in rows:
        by.setdefault((r["problem"], r["noise"], r["budget"], r["optimiser"]), {})[r["stream"]] = r
    budgets = [int(b) for b in args.budgets.split(",")]
    opts = ["trust_region"] + PEERS
    out = ["| problem | noise | rollouts | " + " | ".join(opts) +
           " | CRN floor | best peer | p (search < best peer) | search distance |",
           "|---|---|---:|" + "---:|" * len(opts) + "---:|---|---:|---:|"]
    summary = []
    for pr in PROBLEMS:
        for nz in args.noise.split(","):
            if not any(k[0] == pr and k[1] == nz for k in by):
                continue
            for b in budgets:
                cells, med = [], {}
                for o in opts:
                    runs = by.get((pr, nz, b, o), {})
                    reg = np.array([runs[s]["regret"] for s in sorted(runs)])
                    if len(reg) == 0:
                        cells.append("–")
                        continue
                    med[o] = np.median(reg)
                    falls = sum(runs[s]["infeasible"] for s in runs)
                    q1, q3 = np.percentile(reg, [25, 75])
                    cell = f"{med[o]:.4f} [{q1:.4f}–{q3:.4f}]"
                    if falls:
                        cell += f" {falls}/{len(reg)} fell"
                    cells.append(cell)
                best = min((o for o in PEERS if o in med), key=lambda o: med[o])
                tr = by[(pr, nz, b, "trust_region")]
                peer = by[(pr, nz, b, best)]
                streams = sorted(set(tr) & set(peer))
                x = np.array([tr[s]["regret"] for s in streams])
                y = np.array([peer[s]["regret"] for s in streams])
                pval = wilcoxon(x, y, alternative="less").pvalue if np.any(x != y) else 1.0
                dist = np.median([tr[s]["distance"] for s in streams])
                floor = by.get((pr, nz, b, "floor"), {})
                floor_cell = f"{np.median([r['regret'] for r in floor.values()]):.4f}" if floor else "–"
                summary.append((pr, nz, b, med["trust_region"], med[best], pval, dist))
                out.append(f"| {pr} | {nz} | {b} | " + " | ".join(cells) +
                           f" | {floor_cell} | {best} | {pval:.3g} | {dist:.3f} |")
    return "\n".join(out), summary


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--streams", type=int, default=20)
    ap.add_argument("--budgets", default="20,40,80")
    ap.add_argument("--noise", default="hash,smooth")
    ap.add_argument("--sd", type=float, default=0.05)
    ap.add_argument("--correlation", type=float, default=0.2)
    ap.add_argument("--seed-key", type=int, default=23,
                    help="key of the noise streams' seeds (tuning/tuning_seeds.h)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--rows", help="also write every run as JSON lines here")
    ap.add_argument("--peers-from", help="take the peers' runs from these JSON lines (an earlier --rows) "
                    "and run only the search")
    ap.add_argument("--search-from", help="with --peers-from: the search's runs too, from these JSON "
                    "lines (the bench program's `run --optimisers trust_region` output)")
    ap.add_argument("--write", help="BENCHMARKS.md to update between the markers")
    args = ap.parse_args()
    rows = collect(args)
    if args.rows:
        with open(args.rows, "w") as f:
            f.writelines(json.dumps(r) + "\n" for r in rows)
    text, summary = table(rows, args)
    falls = sum(r["infeasible"] for r in rows if r["optimiser"] == "trust_region")
    text += (f"\n\nσ = {args.sd} per rollout, smooth noise correlated over {args.correlation} of the range, "
             f"{args.streams} noise streams, seed key {args.seed_key}; hash noise: 1 seed per evaluation, "
             f"smooth noise: budget / 20 seeds per evaluation, 20 evaluations; cells: median regret [25–75 %]; p: one-sided paired "
             f"Wilcoxon over the streams; CRN floor: median regret of the exact minimiser of the smooth cost the optimisers see; "
             f"search distance: median largest |u − u*| of its answer. "
             f"Returned points of the search that fell: {falls}.")
    print(text)
    if args.write:
        doc = open(args.write).read()
        if BEGIN not in doc or END not in doc:
            sys.exit(f"{args.write}: markers {BEGIN} / {END} not found")
        head, rest = doc.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        with open(args.write, "w") as f:
            f.write(head + BEGIN + "\n" + text + "\n" + END + tail)


if __name__ == "__main__":
    main()
