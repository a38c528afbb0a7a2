#!/usr/bin/env bash
# usage: out_of_tree_plugin.sh <source dir> <build dir> <ramppi executable>
set -euo pipefail
src=$1 build=$2 ramppi=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$src/examples/out_of_tree_risk" && tar --exclude=./build -cf - .) | tar -xf - -C "$work"
cmake -S "$work" -B "$work/build" -Dramppi_DIR="$build" >/dev/null
cmake --build "$work/build" >/dev/null
test -f "$work/build/ramppi_upper_semideviation.so"
# The host lists it, validates a config naming it, and runs a controller with it.
# (output to files first: grep -q would close the pipe early and pipefail would see SIGPIPE)
"$ramppi" plugins --path "$work/build" > "$work/plugins.txt"
grep -q "upper_semideviation" "$work/plugins.txt"
"$ramppi" validate "$work/example.toml" > "$work/validate.txt"
grep -q "metric upper_semideviation" "$work/validate.txt"
"$ramppi" run "$work/example.toml" --out "$work/run" --quiet
grep -q '"iterations"' "$work/run/summary.json"
# A wrong parameter is reported against the plugin's own table.
sed 's/kappa = 0.5/kappa = 1.5/' "$work/example.toml" > "$work/bad.toml"
if "$ramppi" validate "$work/bad.toml" 2> "$work/err.txt"; then echo "expected a failure"; exit 1; fi
grep -q "upper_semideviation.kappa = 1.5: must be \[0, 1\]" "$work/err.txt"
echo "out-of-tree plugin built, loaded and run"
