#!/usr/bin/env bash
# The in-process stack (iahrl_rollout) against the graph, and the oracle against a constant
# behaviour, on a few episodes:
#  1. H-RANDOM on four_way and "always keep lane fast" on the lane change drive exactly the
#     episodes `iahrl launch` drives (the per-episode lines are compared: outcome, steps, return);
#  2. the oracle is at least as good as always-go on every episode: it succeeds wherever always-go
#     does, never in more steps (its continuation is go, so always-go is one of the plans it
#     compares at the first decision, and each later decision only keeps or improves it).
# usage: rollout_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$src"
lines() { grep -oE 'episode [0-9]+ \(seed [0-9]+\): [a-z_]+ after [0-9]+ steps, return [-0-9.e+]+' "$1"; }

compare() {  # name, rollout args, launch args
  local name=$1 rargs=$2 largs=$3
  # shellcheck disable=SC2086
  "$build/bin/iahrl_rollout" $rargs >"$work/$name.rollout" 2>&1
  # shellcheck disable=SC2086
  "$build/bin/iahrl" launch $largs --set metrics.output_dir="$work/$name" >"$work/$name.graph" 2>&1
  lines "$work/$name.rollout" >"$work/$name.a"
  lines "$work/$name.graph" >"$work/$name.b"
  if [[ ! -s $work/$name.a ]] || ! diff "$work/$name.a" "$work/$name.b"; then
    echo "FAIL: $name: the in-process stack and the graph drive different episodes"
    cat "$work/$name.rollout" "$work/$name.graph" | tail -40
    exit 1
  fi
  echo "ok: $name: $(wc -l <"$work/$name.a") identical episodes"
}
compare h_random "--task four_way --policy h_random --episodes 3 --seed 1000000 --decision-seed 1" \
  "bringup/four_way_h_random.yaml --set metrics.episodes=3"
compare keep_fast "--task lane_change --policy fixed:1 --episodes 2 --seed 1000000" \
  "bringup/lane_change_h_random.yaml --set decision.mode=fixed --set decision.action=1 --set metrics.episodes=2"

"$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --episodes 4 --seed 1000000 >"$work/go" 2>&1
"$build/bin/iahrl_rollout" --task four_way --policy oracle --episodes 4 --seed 1000000 >"$work/oracle" 2>&1
paste -d' ' <(lines "$work/go") <(lines "$work/oracle") | awk '
  { go_ok = ($5 == "success"); or_ok = ($15 == "success");
    if (go_ok && !or_ok) { print "FAIL: episode " $2 ": always-go succeeds, the oracle does not"; bad = 1 }
    if (go_ok && or_ok && $17 + 0 > $7 + 0) { print "FAIL: episode " $2 ": the oracle needs " $17 " steps, always-go " $7; bad = 1 }
    n++ }
  END { if (n != 4) { print "FAIL: expected 4 episodes of each, got " n; bad = 1 }
        if (!bad) print "ok: the oracle is at least as good as always-go on " n " episodes"; exit bad }'
