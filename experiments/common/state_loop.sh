# Sourced by the bench scripts that run `ramppi bench` at each state of a file
# (risk_filter_noise.sh, update_spread.sh, risk_probe.sh). Sets root (the repository) and work
# (the folder for their per-state CSVs: $KEEP when set, and kept; else a temp folder, removed
# on exit), and defines
#   each_state FILE FUNCTION   FUNCTION I STATE for each non-empty line of FILE, I from 1
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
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
