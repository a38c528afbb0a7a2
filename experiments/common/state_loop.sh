# Sourced by the experiment scripts that run `ramppi bench` at each state of a file
# (common/update_spread.sh, 2026-12-13-cpu-alpha-noise/risk_filter_noise.sh,
# 2026-12-14-cpu-risk-probe/risk_probe.sh). Sets root (the repository) and work
# (the folder for their per-state CSVs: $KEEP when set, and kept; else a temp folder, removed
# on exit), and defines
#   each_state FILE FUNCTION   FUNCTION I STATE for each non-empty line of FILE, I from 1
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
if [ -n "${KEEP:-}" ]; then
  work=$KEEP
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
each_state() {
  local file=$1 fn=$2 i=0 state
  while read -r state; do
    [ -n "$state" ] || continue
    i=$((i + 1))
    "$fn" "$i" "$state" < /dev/null
  done < "$file"
}
