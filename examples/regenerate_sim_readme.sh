#!/usr/bin/env bash
# Regenerates the walker's measured figures in sim/README.md: one trial per
# cell (TC, AC10, AC15, AC20 on rigid, 63 and 25 kN/m; seed 1, 200 strides,
# `ankletune simulate` then `ankletune analyze`), written between the
# README's markers (examples/regenerate_common.sh):
#   block walker-cells   stride time, belt deflection, quasi-stiffness at 60 %
#                        of stance, MOS_ML per cell; speed, MOS, λ and peak
#                        motor power ranges; a real person's λ under the same
#                        analysis (Moore et al., when ../shared/realdata is there)
#   block walker-checks  the GaitMonitor checks of the simulate summaries
#                        (unloaded and crossing stances, vertical GRF peaks,
#                        net prosthetic ankle work, CoM vertical excursion)
#   block walker-limits  (README.md, "Known limits") the same trials in one sentence
#   block moore-curves   the walker's mean stride curves against a real
#                        person's (the printout of MooreComparison.
#                        WalkerCurvesFollowARealPersonsWhereTheyDo, 2 × 40
#                        strides; needs ../shared/realdata and the test binary,
#                        MOORE_TEST, default build/tests/sim/sim_moore_comparison_test)
# Usage: examples/regenerate_sim_readme.sh [OUT_DIR]   (default out/sim_readme)
#   ANKLETUNE=path/to/ankletune (default: the Release build, made if missing);
#   JOBS=N cells at once (default 2); ANKLETUNE_REALDATA_DIR (default ../shared/realdata);
#   REUSE=1 rewrites the blocks from the trials already in OUT_DIR (a change of
#   the text only, never after a change to sim/).
# Cost: 12 simulations of 200 strides, 13 analyses and the 2 × 40-stride
# Moore comparison: 104 s of CPU (user + sys, /usr/bin/time; 7.4 min wall at
# load ≈ 10 on two cores). Run it after every change to sim/ and commit
# sim/README.md with the change.
set -euo pipefail
cd "$(dirname "$0")/.."
source examples/regenerate_common.sh
out=${1:-out/sim_readme}
bin=$(ankletune_binary)
realdata=${ANKLETUNE_REALDATA_DIR:-../shared/realdata}
mkdir -p "$out"
rm -f "$out"/*.md

# One config per cell, from the example's subject and walking speed.
cells=()
for ctrl in tc ac10 ac15 ac20; do
  for terrain in rigid 63 25; do
    cell=${ctrl}_${terrain}
    cells+=("$cell")
    k=$([ "$terrain" = rigid ] && echo '"rigid"' || echo "$terrain.0")
    {
      printf '[subject]\nmass_kg = 59.0\nleg_length_m = 0.9\n\n'
      printf '[terrain]\nleft_kn_per_m = %s\nright_kn_per_m = %s\n\n' "$k" "$k"
      printf '[walking]\nspeed_m_per_s = 0.65\n\n'
      if [ "$ctrl" = tc ]; then
        printf '[controller]\nkind = "tibia"\n\n'
      else
        printf '[controller]\nkind = "admittance"\nk_d_nm_per_deg = %s.0\nfeedback_gain_k = 0.45\nb_d_nms_per_deg = 0.0\n\n' "${ctrl#ac}"
      fi
      printf '[trial]\nstrides = 200\nseed = 1\n'
    } > "$out/$cell.toml"
  done
done

start=$(date +%s)
run_cell() {  # simulate + analyze one cell; a fall is reported, not fatal
  local bin=$1 out=$2 cell=$3
  "$bin" simulate "$out/$cell.toml" --out "$out/$cell" --quiet --force > "$out/$cell.simulate.txt" || true
  "$bin" analyze "$out/$cell" --out "$out/$cell.analysis" --force > "$out/$cell.analyze.txt" 2>&1 || true
}
export -f run_cell
reuse=${REUSE:-0}
[ "$reuse" = 1 ] || printf '%s\n' "${cells[@]}" | xargs -P "${JOBS:-2}" -I{} bash -c 'run_cell "$@"' _ "$bin" "$out" {}
moore=""
if [ "$reuse" = 1 ] && [ -f "$out/moore.analysis/analysis.json" ]; then
  moore="$out/moore.analysis/analysis.json"
elif [ -f "$realdata/moore2013_UnpertPre_data.csv" ]; then
  "$bin" import "$realdata/moore2013_UnpertPre_data.csv" \
    --map datasets/example/maps/moore2013_treadmill.toml --out "$out/moore" --force > "$out/moore.import.txt"
  "$bin" analyze "$out/moore" --out "$out/moore.analysis" --force > "$out/moore.analyze.txt" 2>&1
  moore="$out/moore.analysis/analysis.json"
fi
moore_test=${MOORE_TEST:-build/tests/sim/sim_moore_comparison_test}
moore_curves=""
if [ "$reuse" = 1 ] && [ -f "$out/moore_comparison.txt" ]; then
  moore_curves="$out/moore_comparison.txt"
elif [ -n "$moore" ] && [ -x "$moore_test" ]; then
  "$moore_test" --gtest_filter=MooreComparison.WalkerCurvesFollowARealPersonsWhereTheyDo \
    > "$out/moore_comparison.txt"
  moore_curves="$out/moore_comparison.txt"
fi
seconds=$(( $(date +%s) - start ))

/usr/bin/python3 - "$out" "$seconds" "$("$bin" --version)" "$moore" "$moore_curves" <<'EOF'
import json, os, re, sys, textwrap
out, seconds, version, moore, moore_curves = sys.argv[1:6]
ctrls = [("tc", "TC"), ("ac10", "AC10"), ("ac15", "AC15"), ("ac20", "AC20")]
terrains = [("rigid", "rigid"), ("63", "63 kN/m"), ("25", "25 kN/m")]
S, A = {}, {}
for c, _ in ctrls:
    for t, _ in terrains:
        cell = "%s_%s" % (c, t)
        p = os.path.join(out, cell + ".summary.json")
        if not os.path.exists(p):
            sys.exit("%s: missing (see %s)" % (p, os.path.join(out, cell + ".simulate.txt")))
        S[cell] = json.load(open(p))
        a = os.path.join(out, cell + ".analysis", "analysis.json")
        if not os.path.exists(a):
            sys.exit("%s: missing (see %s)" % (a, os.path.join(out, cell + ".analyze.txt")))
        A[cell] = json.load(open(a))

def rng(v, fmt):
    lo, hi = fmt % min(v), fmt % max(v)
    return lo if lo == hi else "%s-%s" % (lo, hi)
def mos(a, side, d):
    return a["mos"][side]["%s_mm" % d]["mean"]
falls = [c for c in S if S[c]["fell"]]
def para(lines, text, indent=""):
    lines.extend(textwrap.wrap(text, 76, initial_indent=indent, subsequent_indent=indent,
                               break_on_hyphens=False, break_long_words=False))
cells_txt = []
w = cells_txt.append
para(cells_txt, "One trial per cell, seed 1, 200 strides (`ankletune simulate` then "
     "`ankletune analyze`; %s): stride time, deflection prosthetic / intact belt, "
     "quasi-stiffness at 60 %% stance from the analysis (N·m/deg), MOS_ML "
     "prosthetic / intact (mm)%s:" % (version, "" if not falls else "; fell: " + ", ".join(sorted(falls))))
w("")
w("| controller | rigid | 63 kN/m | 25 kN/m |")
w("|---|---|---|---|")
for c, cname in ctrls:
    row = []
    for t, _ in terrains:
        cell = "%s_%s" % (c, t)
        s, a = S[cell], A[cell]
        txt = "%.2f s" % s["mean_stride_time_s"]
        if t != "rigid":
            txt += ", %.1f / %.1f mm" % (s["peak_deflection_left_mm"], s["peak_deflection_right_mm"])
        txt += ", QS %.2f" % a["quasi_stiffness"]["at_60pct_stance_nm_per_deg"]
        txt += ", MOS_ML %.0f / %.0f" % (mos(a, "left", "ml"), mos(a, "right", "ml"))
        row.append(txt)
    w("| %s | %s |" % (cname, " | ".join(row)))
w("")
speeds = [S[c]["mean_speed_m_per_s"] for c in S]
ap = [mos(A[c], side, "ap") for c in A for side in ("left", "right")]
ml = [mos(A[c], side, "ml") for c in A for side in ("left", "right")]
ls = [A[c]["lyapunov"][d]["lambda_s"]["mean"] for c in A for d in ("ml", "ap", "vt")]
ll = [A[c]["lyapunov"][d]["lambda_l"]["mean"] for c in A for d in ("ml", "ap", "vt")]
text = ("Speed %s m/s everywhere; MOS_AP %s mm (the paper's 140-300), MOS_ML %s mm "
        "(the paper's 6-40). λ_S %s and λ_L %s /stride (normalisation: %s; strides: %s)." %
        (rng(speeds, "%.3f"), rng(ap, "%.0f"), rng(ml, "%.0f"), rng(ls, "%.2f"), rng(ll, "%.3f"),
         "%s, %g samples per stride, gait/README.md" % (A["tc_rigid"]["lyapunov"]["time_normalisation"],
                                                       A["tc_rigid"]["lyapunov"]["samples_per_stride"]),
         A["tc_rigid"]["strides"]["rule"]["text"]))
if moore:
    m = json.load(open(moore))
    text += (" The same analysis of a real person's treadmill walk (Moore et al., "
             "`../shared/realdata/`) gives λ_S %s (ML / AP / VT) and λ_L %s." % (
        " / ".join("%.2f" % m["lyapunov"][d]["lambda_s"]["mean"] for d in ("ml", "ap", "vt")),
        " / ".join("%.3f" % m["lyapunov"][d]["lambda_l"]["mean"] for d in ("ml", "ap", "vt"))))
power = []
for c, cname in ctrls:
    p = [S["%s_%s" % (c, t)]["peak_motor_power_w"] for t, _ in terrains]
    power.append("%s %s W" % (cname, rng(p, "%.0f")))
text += " Peak motor power: %s (the cap is 250 W)." % ", ".join(power)
para(cells_txt, text)

checks = []
w = checks.append
stances = sorted({S[c]["stances"] for c in S})
para(checks, "Per cell: unloaded stances (of %s, both feet), stances loading the other "
     "belt (left / right), mean vertical GRF first peak / valley / second peak "
     "(BW, 5 Hz, both feet), net prosthetic ankle work per stride (J), CoM "
     "vertical excursion (mm). %s, speed %s m/s, stride %s s, deflection %s mm "
     "at 25 kN/m and %s mm at 63 kN/m." % (
    " / ".join(str(n) for n in stances),
    "No fall" if not falls else "Fell: " + ", ".join(sorted(falls)),
    rng(speeds, "%.3f"), rng([S[c]["mean_stride_time_s"] for c in S], "%.2f"),
    rng([S[c][k] for c in S if c.endswith("_25") for k in ("peak_deflection_left_mm", "peak_deflection_right_mm")], "%.0f"),
    rng([S[c][k] for c in S if c.endswith("_63") for k in ("peak_deflection_left_mm", "peak_deflection_right_mm")], "%.1f")))
w("")
w("| cell | unloaded | crossing L / R | vGRF peak / valley / peak | work J | CoM mm |")
w("|---|---|---|---|---|---|")
loaded, over = [], []
for t, _ in terrains:
    for c, cname in ctrls:
        s = S["%s_%s" % (c, t)]
        left = sum(1 for x in s["crossing_stance_strikes_s"] if x["side"] == "left")
        right = sum(1 for x in s["crossing_stance_strikes_s"] if x["side"] == "right")
        w("| %s %s | %d | %d / %d | %.2f / %.2f / %.2f | %.2f | %.0f |" % (
            cname, t, s["unloaded_stances"], left, right, s["mean_vgrf_first_peak_bw"],
            s["mean_vgrf_valley_bw"], s["mean_vgrf_second_peak_bw"],
            s["mean_net_prosthetic_ankle_work_j"], s["mean_com_vertical_excursion_mm"]))
        loaded.append(100.0 * (1.0 - s["unloaded_stances"] / s["stances"]))
        over.append(sum(1 for x in s["stance_max_vgrf_bw"] if x > 1.5))
w("")
mass = 59.0
work = [S[c]["mean_net_prosthetic_ankle_work_j"] for c in S]
para(checks, "The feet stay loaded from strike to toe-off in %s %% of stances; %s "
     "1.5 BW at 5 Hz. Net prosthetic ankle work %s J per stride (%s J/kg at %.0f kg)." % (
    rng(loaded, "%.1f"),
    "no stance exceeds" if max(over) == 0 else "at most %d stance%s per trial exceed%s" % (
        max(over), "" if max(over) == 1 else "s", "s" if max(over) == 1 else ""),
    rng(work, "%.2f"), rng([x / mass for x in work], "%.3f"), mass))

# README.md's "Known limits": the same trials, in one sentence.
limits = []
inside = (min(ap) >= 140 and max(ap) <= 300 and min(ml) >= 6 and max(ml) <= 40)
text = ("Its feet stay loaded from strike to toe-off in ≥ %.1f %% of stances; its "
        "MOS_AP %s mm and MOS_ML %s mm lie %s the paper's ranges (140-300 and 6-40); "
        "net prosthetic ankle work ≤ %.3f J/kg per stride; λ_S %s and λ_L %s /stride" % (
            min(loaded), rng(ap, "%.0f"), rng(ml, "%.0f"), "inside" if inside else "partly outside",
            max(work) / mass, rng(ls, "%.2f"), rng(ll, "%.3f")))
if moore:
    text += (", where a real person's walk under the same analysis gives λ_S %s and λ_L %s "
             "(Moore et al.)" % (
                 rng([m["lyapunov"][d]["lambda_s"]["mean"] for d in ("ml", "ap", "vt")], "%.2f"),
                 rng([m["lyapunov"][d]["lambda_l"]["mean"] for d in ("ml", "ap", "vt")], "%.3f")))
text += "; the paper's are 5-9 and 0.1-0.6."
para(limits, text)

curves = []
if moore_curves:
    names = [("hip angle, intact", "hip angle, intact (rad)", "0.9"),
             ("knee angle, intact", "knee angle, intact (rad)", "0.9"),
             ("ankle angle, intact", "ankle angle, intact (rad)", "0.8"),
             ("ankle angle, prosthetic", "ankle angle, prosthetic (rad)", "0.8"),
             ("ankle moment/kg, intact", "ankle moment, intact (N·m/kg)", "0.9"),
             ("ankle moment/kg, prosthetic", "ankle moment, prosthetic (N·m/kg)", "0.9"),
             ("vertical GRF/BW, intact", "vertical GRF, intact (BW)", "0.9"),
             ("vertical GRF/BW, prosthetic", "vertical GRF, prosthetic (BW)", "0.9"),
             ("CoM height", "CoM height (m)", "-")]
    got, com, trial = {}, {}, None
    for line in open(moore_curves, encoding="utf-8"):
        m = re.match(r"== (\S+), rigid", line)
        if m:
            trial = m.group(1)
            continue
        m = re.match(r"(.+?)\s+r\s+(-?[0-9.]+)\s+RMS\s+([0-9.]+)", line)
        if m and trial:
            got[(trial, m.group(1).strip())] = (float(m.group(2)), float(m.group(3)))
        m = re.match(r"CoM excursion walker ([0-9.]+) mm, person ([0-9.]+) mm", line)
        if m and trial:
            com[trial] = (float(m.group(1)), float(m.group(2)))
    w = curves.append
    w("  | curve | TC | AC15 | goal r |")
    w("  |---|---|---|---|")
    for key, name, goal in names:
        cells = []
        for trial in ("TC", "AC15"):
            if (trial, key) not in got:
                sys.exit("%s: no row '%s' for %s" % (moore_curves, key, trial))
            r, rms = got[(trial, key)]
            cells.append("%.3f / %s" % (r, ("%.4f" if key == "CoM height" else "%.3f") % rms))
        w("  | %s | %s | %s |" % (name, " | ".join(cells), goal))
    w("")
    para(curves, "CoM vertical excursion (mean stride curve) %.1f / %.1f mm against the "
         "person's %.1f mm." % (com["TC"][0], com["AC15"][0], com["TC"][1]), "  ")

for block, lines in (("walker-cells", cells_txt), ("walker-checks", checks), ("moore-curves", curves),
                     ("walker-limits", limits)):
    if not lines:
        continue
    with open(os.path.join(out, block + ".md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
EOF
for block in walker-cells walker-checks moore-curves; do
  [ -f "$out/$block.md" ] || { echo "block $block: not regenerated (no real data or no $moore_test)" >&2; continue; }
  write_generated_block sim/README.md examples/regenerate_sim_readme.sh "$block" "$out/$block.md"
done
write_generated_block README.md examples/regenerate_sim_readme.sh walker-limits "$out/walker-limits.md"
