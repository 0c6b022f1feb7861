#!/usr/bin/env bash
# Regenerates the user guide's report screenshots (docs/img/*_report.png) from the current
# outputs of the examples:
#
#   bash tools/figures.sh            (needs Debian's chromium and ../shared/data)
#
# 1. builds the CLI (debug) and runs examples/lab_walk, winter, opensim_gait, jump, body44_jump
#    and body44_walk into target/figures/<name>
#    (and examples/winter_swing and examples/winter_muscles for the guide's SVG plots);
# 2. takes a headless-Chromium screenshot of each report.html#t=T (opened paused at T) into
#    docs/img/<name>_report.png (1100 × 1000 px: the page's top, the stick figure, the summary
#    and the first plots); a PNG over 200 KB is an error (the guide's images are kept small).
# 3. copies the guide's SVG plots from the same outputs: winter/joint_moments.svg,
#    winter_swing/forward_hip.svg, winter_muscles/joint_reactions_muscles_knee.svg.
# Exits non-zero if a run or a screenshot fails.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$ROOT/target/figures
FIG=$ROOT/docs/img
command -v chromium >/dev/null 2>&1 || { echo "chromium is not installed (apt-get install chromium)"; exit 1; }
mkdir -p "$OUT" "$FIG"
(cd "$ROOT" && nice cargo build -q -p myodyn)
BIN=$ROOT/target/debug/myodyn
for spec in lab_walk:2.9 winter:0.5 opensim_gait:1.0 jump:0.9 body44_jump:0.9 body44_walk:1.0; do
  name=${spec%%:*}; t=${spec#*:}
  rm -rf "$OUT/$name"
  (cd "$ROOT" && "$BIN" run "examples/$name/study.toml" --out "$OUT/$name" >"$OUT/$name.log" 2>&1) || { cat "$OUT/$name.log"; exit 1; }
  png=$FIG/${name}_report.png
  rm -f "$png"
  timeout 120 chromium --headless --disable-gpu --no-sandbox --hide-scrollbars --no-first-run \
    --user-data-dir="$OUT/.chromium-profile" --host-resolver-rules="MAP * ~NOTFOUND" \
    --window-size=1100,1000 --virtual-time-budget=1000 \
    --screenshot="$png" "file://$OUT/$name/report.html#t=$t" >/dev/null 2>&1 || true
  [ -s "$png" ] || { echo "no screenshot of $OUT/$name/report.html"; exit 1; }
  size=$(stat -c %s "$png")
  [ "$size" -le 204800 ] || { echo "$png is $size bytes (over 200 KB)"; exit 1; }
  echo "docs/img/${name}_report.png ($((size / 1024)) KB) <- $OUT/$name/report.html#t=$t"
done
# the guide's SVG plots, from the current outputs
for spec in winter_swing winter_muscles; do
  rm -rf "$OUT/$spec"
  (cd "$ROOT" && "$BIN" run "examples/$spec/study.toml" --out "$OUT/$spec" >"$OUT/$spec.log" 2>&1) || { cat "$OUT/$spec.log"; exit 1; }
done
for pair in winter/joint_moments.svg:winter_joint_moments.svg winter_swing/forward_hip.svg:winter_swing_forward_hip.svg \
            winter_muscles/joint_reactions_muscles_knee.svg:winter_knee_reaction_muscles.svg; do
  src=$OUT/${pair%%:*}; dst=$FIG/${pair#*:}
  [ -s "$src" ] || { echo "no $src"; exit 1; }
  cp "$src" "$dst"
  echo "docs/img/${pair#*:} <- $src"
done
