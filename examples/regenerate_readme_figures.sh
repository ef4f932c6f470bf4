#!/usr/bin/env bash
# Regenerates the demo's figures and numbers that README.md quotes, so that a
# figure and its source stay together:
#   docs/figures/demo_delta_lambda.png        Δλ, one panel per terrain
#   docs/figures/demo_mos.png                 MOS per direction and side
#   docs/figures/demo_quasi_stiffness_ac10_63.png
# and, between README.md's markers (examples/regenerate_common.sh):
#   block demo-outcome   the job's stage times, what it tuned and how the
#                        costs compare, the summary table the demo prints
#   block demo-sessions  the AC's quasi-stiffness at 60 % of stance against
#                        K_d per session, the λ and MOS ranges, the stride rule
# Usage: examples/regenerate_readme_figures.sh [OUT_DIR]   (default out/demo)
#   ANKLETUNE=path/to/ankletune to use an existing build (default: the
#   Release build scripts/demo makes, built here if missing).
# Cost: the demo job, about 10 CPU minutes (195 s wall on two idle cores);
# `ankletune run` caches every stage, so a second run only rewrites the text.
# Stage times are kept per stage hash in OUT_DIR/regenerate_stage_times.json,
# so a cached stage reports the time it took when it ran. The walker (sim/)
# changes the numbers, never the script: run it again after any change there
# and commit docs/figures/ and README.md with the change.
set -euo pipefail
cd "$(dirname "$0")/.."
source examples/regenerate_common.sh
out=${1:-out/demo}
bin=$(ankletune_binary)
mkdir -p "$out" docs/figures
"$bin" run examples/demo.toml --out "$out" | tee "$out/regenerate_run.txt"

/usr/bin/python3 - "$out" "$("$bin" --version)" <<'EOF'
import glob, json, os, re, shutil, sys, textwrap
out, version = sys.argv[1], sys.argv[2]
figs = os.path.join(out, "report", "out", "figures")

# Figures: picked by what their manifests (<name>.plot.json) say they plot.
def manifest(stem, needle=""):
    for p in sorted(glob.glob(os.path.join(figs, "*_%s.plot.json" % stem))):
        m = json.load(open(p))
        if needle in m["caption"]:
            return p[: -len(".plot.json")]
    sys.exit("no %s figure%s in %s" % (stem, " with '%s'" % needle if needle else "", figs))
for stem, needle, name in [("delta_lambda", "", "demo_delta_lambda.png"),
                           ("mos_bars", "", "demo_mos.png"),
                           ("quasi_stiffness", "AC 10 Nm/deg, 63 kN/m", "demo_quasi_stiffness_ac10_63.png")]:
    shutil.copyfile(manifest(stem, needle) + ".png", os.path.join("docs/figures", name))

def para(lines, text):
    lines.extend(textwrap.wrap(text, 76, break_on_hyphens=False, break_long_words=False))
def rng(v, fmt):
    lo, hi = fmt % min(v), fmt % max(v)
    return lo if lo == hi else "%s-%s" % (lo, hi)

# Stage times, by stage hash: a cached stage keeps the time it ran in.
times_path = os.path.join(out, "regenerate_stage_times.json")
times = json.load(open(times_path)) if os.path.exists(times_path) else {}
stages = []
for line in open(os.path.join(out, "regenerate_run.txt"), encoding="utf-8"):
    m = re.match(r"(\w+): (ran ([0-9.]+) s|cached)\s+\[([0-9a-f]+)\]", line)
    if not m:
        continue
    stage, seconds, key = m.group(1), m.group(3), m.group(4)
    if seconds is not None:
        times[key] = float(seconds)
    stages.append((stage, times.get(key)))
json.dump(times, open(times_path, "w"), indent=1)
if not stages:
    sys.exit("%s: no stage lines" % os.path.join(out, "regenerate_run.txt"))

outcome = []
known = [(s, t) for s, t in stages if t is not None]
para(outcome, "The job's stages (%s, on this machine): %s; %.0f s in all%s." % (
    version, ", ".join("%s %.1f\u00a0s" % (s, t) for s, t in known), sum(t for _, t in known),
    "" if len(known) == len(stages) else
    " (times unknown for %s: cached before this script kept them)" % ", ".join(s for s, t in stages if t is None)))
outcome.append("")
result = json.load(open(os.path.join(out, "tune", "out", "result.json")))
logged_kd = sorted({t["x"][0] for run in result["runs"] for t in run["trials"]
                    if t.get("admittance")})
parts = []
for run in sorted(result["runs"], key=lambda r: r["terrains"]):
    kd, c = run["optimum"]["K_d_nm_per_deg"], run["cost"]
    where = ("the top of the logged range" if abs(kd - logged_kd[-1]) < 1e-9 else
             "the bottom of the logged range" if abs(kd - logged_kd[0]) < 1e-9 else "inside the logged range")
    acs = {k: c[k] for k in ("ac10", "ac15", "ac20")}
    below = [k.upper() for k, v in acs.items() if c["tc"] < v]
    tc = ("lower than every AC's" if len(below) == 3 else
          "higher than every AC's" if not below else "lower than %s's only" % ", ".join(below))
    parts.append("on %s kN/m it tunes K_d to %.2f N·m/deg (%s), tuned cost %.3f, and the TC's "
                 "cost (3 by construction) is %s (best AC %.3f)" % (
                     " + ".join(run["terrains"]), kd, where, c["tuned"], tc, min(acs.values())))
para(outcome, "On the present walker, with the logged AC settings at K_d = %s N·m/deg: %s." % (
    ", ".join("%g" % k for k in logged_kd), "; ".join(parts)))
outcome.append("")
summary = open(os.path.join(out, "summary", "summary.md"), encoding="utf-8").read().rstrip("\n")
outcome += summary.split("\n")

rows, lam_s, lam_l, mos_ml, mos_ap, rules = [], [], [], [], [], set()
for p in sorted(glob.glob(os.path.join(out, "analyze", "*", "analysis.json"))):
    a = json.load(open(p))
    s = a["session"]
    rules.add(a["strides"]["rule"]["text"])
    for d in ("ml", "ap", "vt"):
        l = a.get("lyapunov", {}).get(d, {})
        if "lambda_s" in l:
            lam_s.append(l["lambda_s"]["mean"]); lam_l.append(l["lambda_l"]["mean"])
    for side in ("left", "right"):
        m = a.get("mos", {}).get(side, {})
        if isinstance(m.get("ml_mm", {}).get("mean"), (int, float)):
            mos_ml.append(m["ml_mm"]["mean"]); mos_ap.append(m["ap_mm"]["mean"])
    kd = s.get("k_d_nm_per_deg")
    q = a.get("quasi_stiffness", {}).get("at_60pct_stance_nm_per_deg")
    if kd and isinstance(q, (int, float)):
        rows.append((s.get("controller_label", "AC"), s.get("terrain_label", "?"), kd, q, 100.0 * (q - kd) / kd))
sessions = ["| AC session | terrain | K_d [N·m/deg] | quasi-stiffness at 60 % stance | deviation |",
            "|---|---|---|---|---|"]
sessions += ["| %s | %s | %g | %.2f | %+.1f %% |" % r for r in rows]
sessions.append("")
text = ""
if rows:
    worst = max(rows, key=lambda r: abs(r[4]))
    text += "Largest deviation from K_d: %+.1f %% (%s, %s). " % (worst[4], worst[0], worst[1])
if lam_s:
    text += ("λ_S %s /stride, λ_L %s /stride over every session and direction. " %
             (rng(lam_s, "%.2f"), rng(lam_l, "%.3f")))
if mos_ml:
    text += "MOS_ML %s mm, MOS_AP %s mm over every session and side. " % (
        rng(mos_ml, "%.1f"), rng(mos_ap, "%.0f"))
text += "Stride rule: %s." % "; ".join(sorted(rules))
para(sessions, text)

for block, lines in (("demo-outcome", outcome), ("demo-sessions", sessions)):
    with open(os.path.join(out, "readme_" + block + ".md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
print("wrote docs/figures/demo_delta_lambda.png, demo_mos.png, demo_quasi_stiffness_ac10_63.png")
EOF
for block in demo-outcome demo-sessions; do
  write_generated_block README.md examples/regenerate_readme_figures.sh "$block" "$out/readme_$block.md"
done
