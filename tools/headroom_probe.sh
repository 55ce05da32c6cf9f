#!/usr/bin/env bash
# What a high level could learn from its observation on one task: records always-go's decisions
# labelled by the oracle and the oracle's own (iahrl_rollout --record, seeds 5000000...), fits the
# attention network to them (iahrl_clone_policy: the oracle's choices, and the paired advantage
# of each behaviour, network seeds 0 1 2) and evaluates each fit, always-go and the oracle with
# 4 s and 6 s of foresight on the calibration seeds (7000000..., never the evaluation seeds).
#
#   tools/headroom_probe.sh TASK [RECORD_EPISODES (300)] [EVAL_EPISODES (100)] [FUTURE (exact)]
#                           [--set KEY=VALUE]...
#
# FUTURE frozen: the oracle without foresight (iahrl_rollout --future frozen) labels the records
# and is the oracle evaluated (to the end, with 4 s and 6 s of foresight); every label is then a
# function of the state at its decision. Each --set goes to every iahrl_rollout call (the task
# and predictor overrides, e.g. --set paths=signals --set observe_points=12). Work files in
# build/headroom/TASK/ (TASK_frozen/ with FUTURE frozen, and _KEY-VALUE per --set; the records of
# RECORD_EPISODES episodes, go_N.csv and oracle_N.csv, are reused when present, and always-go's
# and the oracles' rows by every probe whose settings differ from theirs in observe_points
# alone; they know nothing of the build that wrote them, so after a change of the task's setup,
# e.g. bringup/params/junctions.yaml, start from an empty IAHRL_BUILD_DIR/headroom). ~20-40 min per
# task on two cores. README's "Where the headroom is" comes from it.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
positional=()  # up to the first --set
while (($#)) && [[ $1 != --set ]]; do
  positional+=("$1")
  shift
done
((${#positional[@]} >= 1 && ${#positional[@]} <= 4)) ||
  { echo "usage: tools/headroom_probe.sh TASK [RECORD_EPISODES] [EVAL_EPISODES] [FUTURE] [--set KEY=VALUE]..." >&2; exit 2; }
task=${positional[0]}
records=${positional[1]:-300}
episodes=${positional[2]:-100}
future=${positional[3]:-exact}
[[ $future == exact || $future == frozen ]] || { echo "FUTURE must be exact or frozen" >&2; exit 2; }
sets=()
suffix=
base_suffix=  # without the observation's settings: what always-go and the oracles depend on
while (($#)); do
  [[ $1 == --set && $# -ge 2 && $2 == *=* ]] || { echo "expected --set KEY=VALUE, got '$1'" >&2; exit 2; }
  sets+=(--set "$2")
  suffix+=_${2/=/-}
  [[ $2 == observe_points=* ]] || base_suffix+=_${2/=/-}
  shift 2
done
bin=${IAHRL_BUILD_DIR:-build}/bin
work=${IAHRL_BUILD_DIR:-build}/headroom/$task$([[ $future == frozen ]] && echo _frozen)
dir=$work$suffix
# Always-go's and the oracles' rows do not read the observation: kept under the settings without
# it, so a probe of another observation (observe_points) reuses them.
rows=$work$base_suffix/rows_$episodes
mkdir -p "$dir" "$rows"
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
[[ -x $bin/iahrl_rollout && -x $bin/iahrl_clone_policy ]] || { echo "build first: tools/quickstart.sh test" >&2; exit 1; }

record() {  # name, policy
  [[ -s $dir/$1.csv ]] && return
  "$bin/iahrl_rollout" --task "$task" --policy "$2" --episodes "$records" --seed 5000000 \
    --future "$future" "${sets[@]}" --record "$dir/$1.tmp" >"$dir/$1.log" 2>&1
  mv "$dir/$1.tmp" "$dir/$1.csv"
}
record "go_$records" fixed:0 &
record "oracle_$records" oracle &
wait

evaluate() {  # label, rollout args...
  local label=$1
  shift
  local row
  row=$("$bin/iahrl_rollout" --task "$task" --episodes "$episodes" --seed 7000000 "${sets[@]}" "$@" 2>/dev/null | tail -1)
  printf '| %s | %s\n' "$label" "$(cut -d'|' -f3- <<<"$row")"
}
kept() {  # file, label, rollout args...: evaluate once, then the kept row
  local file=$rows/$1
  shift
  [[ -s $file ]] || { evaluate "$@" >"$file.tmp" && mv "$file.tmp" "$file"; }
  cat "$file"
}
echo "| $task | AR | AS | SR | CR |"
echo "|---|---:|---:|---:|---:|"
kept go.row "always-go" --policy fixed:0
[[ $future == frozen ]] && kept oracle.row "oracle without foresight" --policy oracle --future frozen
kept oracle_l10.row "oracle ($future), 4 s foresight" --policy oracle --future "$future" --lookahead 10
kept oracle_l30.row "oracle ($future), 6 s foresight" --policy oracle --future "$future" --lookahead 30
for fit in choice advantage; do
  for seed in 0 1 2; do
    "$bin/iahrl_clone_policy" --fit "$fit" --seed "$seed" --data "$dir/go_$records.csv" --data "$dir/oracle_$records.csv" \
      --epochs 60 --out "$dir/${fit}_s$seed.policy" >"$dir/${fit}_s$seed.log"
    evaluate "fit $fit, seed $seed" --policy "file:$dir/${fit}_s$seed.policy"
  done
done
