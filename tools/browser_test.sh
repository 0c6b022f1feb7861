#!/usr/bin/env bash
# Headless-browser test of the self-contained report.html (crates/report/src/html.rs).
#
#   bash tools/browser_test.sh [OUTDIR]        (default target/browser-test)
#   INSTALL=1 bash tools/browser_test.sh       (apt-get install chromium first if absent)
#
# 1. Builds two reports from real data with `cargo run -p myodyn-gait --example gait_report`:
#    a 3D one (Vicon walk, ../shared/data/c3d) and a planar one (Winter's walk).
# 2. For each page, in Debian's chromium (--headless, network disabled):
#    - loads it twice with --virtual-time-budget 300 and 800 ms and --dump-dom: the page must
#      record no error (window.__errors → <pre id="report-errors" data-count="0">), chromium's
#      console log (--enable-logging=stderr --v=0) must hold no error, and the stick figure's
#      data-frame must advance between the two dumps (it plays on load);
#    - loads report.html#t=T1 and #t=T2: paused (same frame at both budgets), the time label
#      shows the frame nearest T (within 0.01 s), and the two frames differ; takes a screenshot at each (OUTDIR/*.png).
# 3. Self-check: a copy of the page with a script error injected must FAIL the error check, so
#    the check is known to be able to fail.
# Exit status non-zero on any failure. Skips (exit 0, with a message) when chromium is absent
# and INSTALL is not 1; .ci/run can call install_chromium first.
set -euo pipefail

# For .ci/run: install Debian's chromium if it is missing (needs root).
install_chromium() {
  if ! command -v chromium >/dev/null 2>&1; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium
  fi
}

ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${1:-$ROOT/target/browser-test}
if ! command -v chromium >/dev/null 2>&1; then
  if [ "${INSTALL:-0}" = 1 ]; then install_chromium; else
    echo "SKIPPED: chromium is not installed (run with INSTALL=1, or apt-get install chromium)"; exit 0
  fi
fi
mkdir -p "$OUT"
(cd "$ROOT" && nice cargo run -q -p myodyn-gait --example gait_report -- "$OUT")
(cd "$ROOT" && nice cargo run -q -p myodyn-report --example report_fixture -- "$OUT/fixture.html")

CHROME=(chromium --headless --disable-gpu --no-sandbox --hide-scrollbars --no-first-run
        --user-data-dir="$OUT/.chromium-profile" --host-resolver-rules="MAP * ~NOTFOUND")
FAIL=0
fail() { echo "FAIL: $*"; FAIL=1; }

# dump URL BUDGET NAME -> OUT/NAME.html (DOM) and OUT/NAME.log (console)
dump() {
  timeout 120 "${CHROME[@]}" --enable-logging=stderr --v=0 --virtual-time-budget="$2" --dump-dom "$1" \
    >"$OUT/$3.html" 2>"$OUT/$3.log" || true
}
attr() { { grep -o "$2=\"[^\"]*\"" "$1" || true; } | sed -n '1s/.*="\(.*\)"/\1/p'; }
# errors NAME: prints the number of errors the page and chromium's console recorded
errors() {
  local n c
  n=$(attr "$OUT/$1.html" data-count); [ -n "$n" ] || n=999
  c=$(grep -E 'CONSOLE|Uncaught' "$OUT/$1.log" | grep -ciE 'error|uncaught' || true)
  echo $((n + c))
}

check_page() { # PAGE T1 T2 TAG
  local page=$1 t1=$2 t2=$3 tag=$4 url="file://$1"
  [ -f "$page" ] || { echo "SKIPPED (data absent): $page"; return; }
  dump "$url" 300 "${tag}_a"; dump "$url" 800 "${tag}_b"
  for d in "${tag}_a" "${tag}_b"; do
    e=$(errors "$d"); [ "$e" = 0 ] || { fail "$tag: $e error(s) in $d"; grep -o '<pre id="report-errors"[^<]*' "$OUT/$d.html" || true; grep -E 'CONSOLE|Uncaught' "$OUT/$d.log" || true; }
  done
  fa=$(attr "$OUT/${tag}_a.html" data-frame); fb=$(attr "$OUT/${tag}_b.html" data-frame)
  echo "$tag: playing, data-frame $fa after 300 ms, $fb after 800 ms"
  [ -n "$fa" ] && [ -n "$fb" ] && [ "$fb" -gt "$fa" ] || fail "$tag: the animation did not advance ($fa -> $fb)"
  local frames=()
  for t in "$t1" "$t2"; do
    dump "$url#t=$t" 300 "${tag}_t${t}_a"; dump "$url#t=$t" 1500 "${tag}_t${t}_b"
    f1=$(attr "$OUT/${tag}_t${t}_a.html" data-frame); f2=$(attr "$OUT/${tag}_t${t}_b.html" data-frame)
    [ "$(errors "${tag}_t${t}_b")" = 0 ] || fail "$tag#t=$t: errors"
    [ -n "$f1" ] && [ "$f1" = "$f2" ] || fail "$tag#t=$t: not paused ($f1 then $f2)"
    label=$({ grep -o '<span id="tlabel">[^<]*' "$OUT/${tag}_t${t}_b.html" || true; } | sed -n '1{s/.*>//; s/ s$//; p}')
    awk -v a="$label" -v b="$t" 'BEGIN { d = a - b; if (a == "" || d > 0.01 || d < -0.01) exit 1 }' \
      || fail "$tag#t=$t: time label '$label' is not the frame nearest $t s"
    echo "$tag#t=$t: paused at data-frame $f2 (label $label s)"
    frames+=("$f2")
    timeout 120 "${CHROME[@]}" --window-size=1280,1100 --virtual-time-budget=1000 \
      --screenshot="$OUT/${tag}_t${t}.png" "$url#t=$t" >/dev/null 2>&1 || true
    [ -s "$OUT/${tag}_t${t}.png" ] || fail "$tag#t=$t: no screenshot"
  done
  [ "${frames[0]}" != "${frames[1]}" ] || fail "$tag: #t=$t1 and #t=$t2 show the same frame"
  cmp -s "$OUT/${tag}_t${t1}.png" "$OUT/${tag}_t${t2}.png" && fail "$tag: the two screenshots are identical"
  echo "$tag: screenshots $OUT/${tag}_t${t1}.png $OUT/${tag}_t${t2}.png"
}

check_page "$OUT/vicon/report.html" 1.5 3.0 vicon
check_page "$OUT/winter/report.html" 0.4 0.9 winter

# 3D view: a mouse drag (synthetic pointer events) on the paused Vicon page rotates the figure
if [ -f "$OUT/vicon/report.html" ]; then
  sed 's#</body>#<script>setTimeout(function () {\
  var s = document.querySelector("\#stick svg"), l = document.querySelector("\#stick svg g[stroke=\\"\#1f4e79\\"] line");\
  var b = l.getAttribute("x1") + "," + l.getAttribute("y1");\
  s.dispatchEvent(new PointerEvent("pointerdown", { clientX: 100, clientY: 100, pointerId: 7, bubbles: true }));\
  s.dispatchEvent(new PointerEvent("pointermove", { clientX: 190, clientY: 130, pointerId: 7, bubbles: true }));\
  s.dispatchEvent(new PointerEvent("pointerup", { clientX: 190, clientY: 130, pointerId: 7, bubbles: true }));\
  document.body.setAttribute("data-rotation", b + "|" + l.getAttribute("x1") + "," + l.getAttribute("y1"));\
}, 200);</script></body>#' "$OUT/vicon/report.html" >"$OUT/vicon/rotate.html"
  dump "file://$OUT/vicon/rotate.html#t=2.0" 1000 rotate_dom
  rot=$(attr "$OUT/rotate_dom.html" data-rotation)
  [ "$(errors rotate_dom)" = 0 ] || fail "rotation: errors on the page"
  before=${rot%|*}; after=${rot#*|}
  if [ -n "$rot" ] && [ "$before" != "$after" ]; then echo "3D rotation: first segment moved from ($before) to ($after) on a drag"; else fail "3D rotation: a drag did not move the figure ($rot)"; fi
fi

# drawing rules on the synthetic fixture page
check_page "$OUT/fixture.html" 0.5 1.5 fixture
F="$OUT/fixture_b.html"
# the line with a NaN gap is two pieces: a path with two move-to commands
# (grep -c, not grep -q: under pipefail an early-exiting grep -q makes the first grep fail on SIGPIPE)
pieces=$(grep -o ' d="M[^"]*"' "$F" | grep -c 'M[^M]*M' || true)
[ "${pieces:-0}" -ge 1 ] || fail "fixture: the NaN gap is bridged (no path with two pieces)"
# no "-0" tick label (the fixture's −0.6 … 0.3 range reaches zero as −5.6e−17 by 0.2-steps)
if grep -qE '>-0(\.0+)?<' "$F"; then fail "fixture: a -0 tick label"; fi
grep -q '>0.0<\|>0<' "$F" || fail "fixture: no zero tick label"
grep -q 'stroke-dasharray="5 3"' "$F" || fail "fixture: no dashed legend swatch"
for s in 'Knee flexion (°)' 'Hip extension moment (N·m/kg)' 'Ankle power (W/kg)' 'Left ± 1 SD' 'Right ± 1 SD' 'Normal (fixture)' 'another &lt;warning&gt; &amp; more'; do
  grep -qF "$s" "$F" || fail "fixture: '$s' not on the page"
done
if grep -q 'knee_flexion_deg' "$F"; then fail "fixture: a raw column name is shown"; fi
echo "fixture: gaps, zero ticks, dashed swatches, band labels and human labels checked"

# self-check: an injected script error must be caught
if [ -f "$OUT/winter/report.html" ]; then
  sed 's/var D = JSON.parse(/var D = notDefinedAnywhere + JSON.parse(/' "$OUT/winter/report.html" >"$OUT/broken.html"
  dump "file://$OUT/broken.html" 300 broken_dom
  e=$(errors broken_dom)
  if [ "$e" = 0 ]; then fail "self-check: the injected error was not detected"; else echo "self-check: injected error detected ($e)"; fi
fi

if [ "$FAIL" = 0 ]; then echo "browser test: OK"; else echo "browser test: FAILED"; exit 1; fi
