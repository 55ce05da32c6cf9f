#!/usr/bin/env bash
# The in-process stack (iahrl_rollout) against the graph, and the oracle against a constant
# behaviour, on a few episodes:
#  1. H-RANDOM on the four junction tasks and "always keep lane fast" on the lane change drive
#     exactly the episodes `iahrl launch` drives (the per-episode lines are compared: outcome, steps, return);
#     the shipped IAHRL and H-CtRL policies (--policy file:) drive the episodes the evaluation
#     bringups drive (the observation is the component's);
#  2. the oracle is at least as good as always-go on every episode: it succeeds wherever always-go
#     does, never in more steps (its continuation is go, so always-go is one of the plans it
#     compares at the first decision, and each later decision only keeps or improves it);
#  3. --record: labelling always-go's decisions with the oracle leaves always-go's episodes as
#     they were; the oracle's record has one row per decision it made; iahrl_clone_policy fits a
#     policy to the records (the oracle's choices, and the paired advantage of each behaviour),
#     each policy file drives an episode, and a file that is not a record is refused;
#  4. --explain accounts for every collision of always-go (one line each, the shares) and does not
#     change the episodes;
#  5. --future frozen: the branches' frozen traffic never leaks into the committed run (labelling
#     always-go's decisions with frozen branches leaves its episodes as they were), the frozen
#     oracle records one row per decision, on traffic without randomness it drives exactly the
#     exact oracle's episodes, and a policy it does not apply to is refused;
#  6. --prediction-error does not change the episodes and scores every later point of the
#     predictions (one line each, t 0.5 to 2.5 s); --clearance needs a policy file; --default K
#     --confidence P with P below any greedy choice's probability drives the greedy episodes, and
#     one without the other is refused;
#  7. feasible:K counts one decision per H steps of its episodes (and drives always-K's episodes
#     where it never leaves K); an out-of-range rule and an unknown fallback are refused.
# usage: rollout_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$src"
lines() { grep -oE 'episode [0-9]+ \(seed [0-9]+\): [a-z_]+ after [0-9]+ steps, return [-0-9.e+]+' "$1"; }

# Runs "$@" into the log $1; a non-zero exit fails the test with its status and the log's tail.
logged() {
  local log=$1 rc=0
  shift
  "$@" >"$log" 2>&1 || rc=$?
  if [[ $rc -ne 0 ]]; then
    echo "FAIL: ${*:1:2} exited $rc"; tail -20 "$log"; exit 1
  fi
}

compare() {  # name, rollout args, launch args
  local name=$1 rargs=$2 largs=$3
  # shellcheck disable=SC2086
  logged "$work/$name.rollout" "$build/bin/iahrl_rollout" $rargs
  # shellcheck disable=SC2086
  logged "$work/$name.graph" "$build/bin/iahrl" launch $largs --set metrics.output_dir="$work/$name"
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
# the other junction tasks, whose low level (bringup/params/junctions.yaml) reference_config repeats
for task in three_way five_way roundabout; do
  compare "h_random_$task" "--task $task --policy h_random --episodes 2 --seed 1000000 --decision-seed 1" \
    "bringup/${task}_h_random.yaml --set metrics.episodes=2"
done
compare keep_fast "--task lane_change --policy fixed:1 --episodes 2 --seed 1000000" \
  "bringup/lane_change_h_random.yaml --set decision.mode=fixed --set decision.action=1 --set metrics.episodes=2"
compare iahrl "--task four_way --policy file:bringup/policies/four_way_iahrl.policy --episodes 3 --seed 1000000" \
  "bringup/four_way_iahrl.yaml --set metrics.episodes=3"
compare hctrl "--task three_way --policy file:bringup/policies/three_way_hctrl.policy --kind hctrl --episodes 3 --seed 1000000" \
  "bringup/three_way_hctrl.yaml --set metrics.episodes=3"

"$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --episodes 4 --seed 1000000 >"$work/go" 2>&1
"$build/bin/iahrl_rollout" --task four_way --policy oracle --episodes 4 --seed 1000000 >"$work/oracle" 2>&1
paste -d' ' <(lines "$work/go") <(lines "$work/oracle") | awk '
  { go_ok = ($5 == "success"); or_ok = ($15 == "success");
    if (go_ok && !or_ok) { print "FAIL: episode " $2 ": always-go succeeds, the oracle does not"; bad = 1 }
    if (go_ok && or_ok && $17 + 0 > $7 + 0) { print "FAIL: episode " $2 ": the oracle needs " $17 " steps, always-go " $7; bad = 1 }
    n++ }
  END { if (n != 4) { print "FAIL: expected 4 episodes of each, got " n; bad = 1 }
        if (!bad) print "ok: the oracle is at least as good as always-go on " n " episodes"; exit bad }'

# 3. records, labels and a cloned policy
"$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --episodes 4 --seed 1000000 \
  --record "$work/go.csv" >"$work/go_labelled" 2>&1
if ! diff <(lines "$work/go") <(lines "$work/go_labelled"); then
  echo "FAIL: labelling always-go's decisions changed its episodes"; exit 1
fi
"$build/bin/iahrl_rollout" --task four_way --policy oracle --episodes 4 --seed 1000000 \
  --record "$work/oracle.csv" >"$work/oracle_rec" 2>&1
decisions=$(sed -nE 's/.*, ([0-9]+) oracle decisions\).*/\1/p' "$work/oracle_rec")
rows=$(($(wc -l <"$work/oracle.csv") - 1))
if [[ -z $decisions || $rows -ne $decisions ]]; then
  echo "FAIL: the oracle made ${decisions:-?} decisions, its record has $rows rows"; exit 1
fi
# the oracle's rows: its choice is the best it found
awk -F, 'NR > 1 && $4 != $5 { bad = 1 } END { exit bad }' "$work/oracle.csv" ||
  { echo "FAIL: an oracle row whose choice is not its best"; exit 1; }
"$build/bin/iahrl_clone_policy" --data "$work/go.csv" --data "$work/oracle.csv" --epochs 3 \
  --valid 0.5 --out "$work/clone.policy" >"$work/clone" 2>&1 || { cat "$work/clone"; exit 1; }
"$build/bin/iahrl_rollout" --task four_way --policy "file:$work/clone.policy" --episodes 1 \
  --seed 1000000 >"$work/clone_run" 2>&1 || { cat "$work/clone_run"; exit 1; }
[[ $(lines "$work/clone_run" | wc -l) -eq 1 ]] || { echo "FAIL: the cloned policy drove no episode"; exit 1; }
"$build/bin/iahrl_clone_policy" --fit advantage --data "$work/go.csv" --epochs 3 --valid 0.5 \
  --out "$work/fit.policy" >"$work/fit" 2>&1 || { cat "$work/fit"; exit 1; }
"$build/bin/iahrl_rollout" --task four_way --policy "file:$work/fit.policy" --episodes 1 \
  --seed 1000000 >"$work/fit_run" 2>&1 || { cat "$work/fit_run"; exit 1; }
[[ $(lines "$work/fit_run" | wc -l) -eq 1 ]] || { echo "FAIL: the fitted policy drove no episode"; exit 1; }
if "$build/bin/iahrl_clone_policy" --data "$work/go" --out "$work/x.policy" >"$work/bad" 2>&1 ||
  ! grep -q "not an iahrl_rollout --record file" "$work/bad"; then
  echo "FAIL: a file that is not a record was accepted or not named"; cat "$work/bad"; exit 1
fi
echo "ok: $rows oracle decisions recorded, a policy cloned from them drives an episode"

# 4. --explain
"$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --episodes 4 --seed 1000000 --explain \
  >"$work/go_explained" 2>&1
if ! diff <(lines "$work/go") <(lines "$work/go_explained"); then
  echo "FAIL: --explain changed always-go's episodes"; exit 1
fi
collided=$(lines "$work/go" | grep -c ': collision after' || true)
explained=$(grep -c '^  collision in episode' "$work/go_explained" || true)
summary=$(grep -E '^[0-9]+ collisions: ' "$work/go_explained" | cut -d' ' -f1)
if [[ $explained -ne $collided || $summary != "$collided" ]]; then
  echo "FAIL: $collided collisions, $explained explained, summary says ${summary:-nothing}"; exit 1
fi
echo "ok: --explain accounts for the $collided collisions of always-go"

# 5. --future frozen
logged "$work/go_frozen" "$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --episodes 4 \
  --seed 1000000 --future frozen --record "$work/go_frozen.csv"
if ! diff <(lines "$work/go") <(lines "$work/go_frozen"); then
  echo "FAIL: labelling always-go's decisions with frozen branches changed its episodes"; exit 1
fi
logged "$work/oracle_frozen" "$build/bin/iahrl_rollout" --task four_way --policy oracle \
  --future frozen --episodes 4 --seed 1000000 --record "$work/oracle_frozen.csv"
decisions=$(sed -nE 's/.*, ([0-9]+) oracle decisions\).*/\1/p' "$work/oracle_frozen")
rows=$(($(wc -l <"$work/oracle_frozen.csv") - 1))
episodes=$(lines "$work/oracle_frozen" | wc -l)
if [[ -z $decisions || $rows -ne $decisions || $episodes -ne 4 ]]; then
  echo "FAIL: the frozen oracle: $episodes episodes, ${decisions:-?} decisions, $rows rows"; exit 1
fi
# With traffic that is deterministic already (no speed noise, no inflow; every foe ignored) a
# freeze changes nothing: the frozen oracle's branches, choices and committed episodes are the
# exact oracle's (its outcome, steps and return come from the run on the real traffic).
for future in exact frozen; do
  logged "$work/det_$future" "$build/bin/iahrl_rollout" --task four_way --policy oracle \
    --future $future --episodes 4 --seed 1000000 --set sigma=0 --set inflow_vph=0
done
if ! diff <(lines "$work/det_exact") <(lines "$work/det_frozen"); then
  echo "FAIL: on deterministic traffic the frozen oracle differs from the exact one"; exit 1
fi
rc=0
"$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --future frozen >"$work/bad" 2>&1 || rc=$?
if [[ $rc -ne 2 ]] || ! grep -q "only with --policy oracle or --record" "$work/bad"; then
  echo "FAIL: --future frozen without the oracle or --record was not refused (exit $rc)"; cat "$work/bad"; exit 1
fi
echo "ok: frozen branches leave the committed episodes as they are, equal the exact oracle's on deterministic traffic; $rows frozen oracle decisions"

# 6. --prediction-error, --clearance
logged "$work/go_scored" "$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --episodes 4 \
  --seed 1000000 --prediction-error
if ! diff <(lines "$work/go") <(lines "$work/go_scored"); then
  echo "FAIL: --prediction-error changed always-go's episodes"; exit 1
fi
scored=$(grep -cE '^  t [0-9.]+ s: [1-9][0-9]* points \([0-9]+ gone\), mean [0-9.]+ m' "$work/go_scored" || true)
if [[ $scored -ne 5 ]] || ! grep -q '^  t 2.5 s: ' "$work/go_scored"; then
  echo "FAIL: --prediction-error scored $scored points of 5"; grep -A6 '^prediction error' "$work/go_scored"; exit 1
fi
rc=0
"$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --clearance >"$work/bad" 2>&1 || rc=$?
if [[ $rc -ne 2 ]] || ! grep -q "only with --policy file:PATH" "$work/bad"; then
  echo "FAIL: --clearance without a policy file was not refused (exit $rc)"; cat "$work/bad"; exit 1
fi
logged "$work/iahrl_default" "$build/bin/iahrl_rollout" --task four_way \
  --policy file:bringup/policies/four_way_iahrl.policy --episodes 3 --seed 1000000 --default 1 --confidence 1e-9
if ! diff "$work/iahrl.a" <(lines "$work/iahrl_default"); then
  echo "FAIL: --default with a confidence every choice has changed the greedy episodes"; exit 1
fi
rc=0
"$build/bin/iahrl_rollout" --task four_way --policy file:bringup/policies/four_way_iahrl.policy \
  --default 1 >"$work/bad" 2>&1 || rc=$?
if [[ $rc -ne 2 ]] || ! grep -q "go together" "$work/bad"; then
  echo "FAIL: --default without --confidence was not refused (exit $rc)"; cat "$work/bad"; exit 1
fi
echo "ok: --prediction-error leaves the episodes as they are and scores 5 points; --clearance needs a policy file; --default/--confidence"

# 7. feasible:K and the longest-safe fallback
logged "$work/feasible" "$build/bin/iahrl_rollout" --task four_way --policy feasible:0 --episodes 4 \
  --seed 1000000 --set fallback=longest_safe
counts=$(sed -nE 's/^feasible:0 left behaviour 0 at ([0-9]+) of ([0-9]+) decisions$/\1 \2/p' "$work/feasible")
left=${counts% *} of=${counts#* }
expected=$(lines "$work/feasible" | awk '{ n += int(($7 + 29) / 30) } END { print n + 0 }')
if [[ -z $counts || $of -ne $expected || $left -gt $of ]]; then
  echo "FAIL: feasible:0 counted '${counts}' (left, decisions; its episodes make $expected decisions)"
  cat "$work/feasible"; exit 1
fi
logged "$work/go_ls" "$build/bin/iahrl_rollout" --task four_way --policy fixed:0 --episodes 4 \
  --seed 1000000 --set fallback=longest_safe
if [[ $left -eq 0 ]] && ! diff <(lines "$work/go_ls") <(lines "$work/feasible"); then
  echo "FAIL: feasible:0 never left go yet drove other episodes than always-go"; exit 1
fi
if [[ $left -gt 0 ]] && diff -q <(lines "$work/go_ls") <(lines "$work/feasible") >/dev/null; then
  echo "FAIL: feasible:0 left go at $left decisions yet drove always-go's episodes"; exit 1
fi
refused() {  # the message expected, then the arguments
  local want=$1 rc=0
  shift
  "$build/bin/iahrl_rollout" --task four_way "$@" --episodes 1 >"$work/bad" 2>&1 || rc=$?
  if [[ $rc -ne 2 ]] || ! grep -q "$want" "$work/bad"; then
    echo "FAIL: '$*' was not refused with '$want' (exit $rc)"; cat "$work/bad"; exit 1
  fi
}
refused "out of range" --policy feasible:2
refused "stop or longest_safe" --policy fixed:0 --set fallback=brake
refused "not with --record" --policy feasible:0 --record "$work/rec.csv"
echo "ok: feasible:0 left go at $left of $of decisions (one per 30 steps of its episodes); a bad rule, fallback or record is refused"
