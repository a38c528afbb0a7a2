# Sourced by the bench/ scripts that run `ramppi bench` over risk settings at fixed states
# (filter_diagnostics.sh, risk_filter_noise.sh, update_spread.sh). Given config=..., sets
#   root   the repository (build/ramppi is there)
#   tmp    a scratch config beside $config, so its relative paths still hold
#   work   a scratch folder
# (both removed on exit) and defines
#   risk_config ALPHA BOUND PENALTY [SEED]   writes $config to $tmp with [controller.risk]'s
#                                            alpha, bound (C_u), penalty (A) and, if given,
#                                            [controller]'s seed replaced
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
tmp=$(mktemp --suffix=.toml -p "$(cd "$(dirname "$config")" && pwd)")
work=$(mktemp -d)
trap 'rm -rf "$tmp" "$work"' EXIT

risk_config() {
  local risk='/^\[controller.risk\]/,/^\[/'
  local args=(-e "$risk s/^alpha = .*/alpha = $1/" -e "$risk s/^bound = .*/bound = $2/"
              -e "$risk s/^penalty = .*/penalty = $3/")
  [ $# -ge 4 ] && args+=(-e "/^\[controller\]/,/^\[/ s/^seed = .*/seed = $4/")
  sed "${args[@]}" "$config" > "$tmp"
}
