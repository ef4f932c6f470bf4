#!/usr/bin/env bash
# Regenerates every figure the READMEs quote from the demo job, so that a
# figure and its source stay together:
#   docs/figures/demo_delta_lambda.png        (README: Δλ, one panel per terrain)
#   docs/figures/demo_mos.png                 (README: MOS per direction and side)
#   docs/figures/demo_quasi_stiffness_ac10_63.png
#   docs/figures/readme_figures.md            the numbers the READMEs quote: the
#       AC's quasi-stiffness at 60 % of stance against K_d (worst deviation),
#       λ_S / λ_L and MOS ranges of the simulated sessions, the demo's tuning
#       summary, the stride rule they were analysed with, and the stage times.
# Usage: examples/regenerate_readme_figures.sh [OUT_DIR]   (default out/demo)
#   ANKLETUNE=path/to/ankletune to use an existing build (default: the
#   Release build scripts/demo makes, built here if missing).
# The walker (sim/) changes the numbers, never the script: run it again
# after any change there and commit docs/figures/ with the change.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/demo}
bin=${ANKLETUNE:-}
if [ -z "$bin" ]; then
  generator=()
  command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
  [ -f build-release/CMakeCache.txt ] || \
    cmake -S . -B build-release "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
          -DANKLETUNE_BUILD_TESTS=OFF -DANKLETUNE_BUILD_BENCH=OFF >/dev/null
  cmake --build build-release -j2 --target ankletune
  bin=build-release/app/ankletune
fi
mkdir -p "$out" docs/figures
start=$(date +%s)
"$bin" run examples/demo.toml --out "$out" | tee "$out/regenerate_run.txt"
seconds=$(( $(date +%s) - start ))
figs="$out/report/out/figures"

# Figures: picked by what their manifests (<name>.plot.json) say they plot.
/usr/bin/python3 - "$figs" "$out" "$seconds" "$("$bin" --version)" <<'EOF'
import glob, json, os, shutil, sys
figs, out, seconds, version = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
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
worst = max(rows, key=lambda r: abs(r[4])) if rows else None
with open("docs/figures/readme_figures.md", "w") as f:
    f.write("<!-- written by examples/regenerate_readme_figures.sh; do not edit by hand -->\n")
    f.write("# Figures quoted in the READMEs\n\n")
    f.write("From `ankletune run examples/demo.toml` (%s), %s s for the job on this machine.\n\n" % (version, seconds))
    f.write("Stride rule: %s.\n\n" % "; ".join(sorted(rules)))
    f.write("| AC session | terrain | K_d [N·m/deg] | quasi-stiffness at 60 % stance | deviation |\n|---|---|---|---|---|\n")
    for r in rows:
        f.write("| %s | %s | %g | %.2f | %+.1f %% |\n" % r)
    if worst:
        f.write("\nLargest deviation from K_d: %+.1f %% (%s, %s).\n" % (worst[4], worst[0], worst[1]))
    if lam_s:
        f.write("\nλ_S %.2f-%.2f /stride, λ_L %.3f-%.3f /stride over every session and direction.\n"
                % (min(lam_s), max(lam_s), min(lam_l), max(lam_l)))
    if mos_ml:
        f.write("MOS_ML %.1f-%.1f mm, MOS_AP %.0f-%.0f mm over every session and side.\n"
                % (min(mos_ml), max(mos_ml), min(mos_ap), max(mos_ap)))
    summary = os.path.join(out, "summary", "summary.md")
    if os.path.exists(summary):
        f.write("\n## Demo summary (`<out>/summary/summary.md`)\n\n")
        f.write(open(summary).read())
print("wrote docs/figures/demo_delta_lambda.png, demo_mos.png, demo_quasi_stiffness_ac10_63.png, readme_figures.md")
EOF
