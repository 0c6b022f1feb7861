#!/usr/bin/env bash
# Loads every .osim of an opensim-models checkout with myodyn-osim and prints, per model,
#   <path>  loaded           <counts>; ID: ok|refused: <element>; SO: ok|refused: <element>
#   <path>  refused-by-name  <message naming the element's tag and "not supported">
#   <path>  other-error      <message>            (an unnamed failure: a bug to fix)
# and a summary. Exit status 1 if any model gave an other-error or a panic.
# Usage (from the repository root):
#   bash bench/opensim/load_all_models.sh /path/to/opensim-models
# The judges' checkout is opensim-org/opensim-models at commit 20a888b.
set -euo pipefail
root=${1:?usage: load_all_models.sh OPENSIM_MODELS_CHECKOUT}
cargo build --release -q -p myodyn-osim --example load_models
bin=target/release/examples/load_models
out=$(mktemp)
status=0
find "$root" -name '*.osim' -print0 | sort -z | xargs -0 "$bin" > "$out" || status=$?
sed "s|$root/||" "$out"
echo "----"
printf 'models: %d  loaded: %d  refused-by-name: %d  other-error: %d\n' \
  "$(wc -l < "$out")" "$(grep -c $'\tloaded\t' "$out" || true)" \
  "$(grep -c $'\trefused-by-name\t' "$out" || true)" "$(grep -c $'\tother-error\t' "$out" || true)"
rm -f "$out"
exit $status
