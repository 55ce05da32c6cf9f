#!/usr/bin/env bash
# A container of the lockstep driving graph killed mid-episode (SIGKILL): the bridge aborts the
# episode in progress (REASON_ABORTED, counted by the metrics as aborted, never as a success),
# the launcher respawns the container (`respawn: true`), and the run goes on to its last
# episode. Asserted on the metrics' results file:
#   - exactly one episode aborted, with steps > 0 (it was in progress) and success false;
#   - every other episode ends normally (success, collision, timeout or off route), the ones
#     after the abort included (they ran with the respawned container);
#   - every other episode is the same, step for step and return for return, as in a run of the
#     same graph without the fault: those before it (the fault did not reach back into them) and
#     those after it (episode i runs with seed + i, and H-RANDOM draws from a seed of its own per
#     episode, so the respawned stack drives them exactly as the first one would have).
# A kill that lands between two episodes (the next start unanswered, nothing in progress) aborts
# nothing: the bridge offers that start again. Then the run is repeated once.
# Usage: abort_test.sh BUILD_DIR
set -uo pipefail
build=$(cd "$1" && pwd)
iahrl="$build/bin/iahrl"
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
tmp=$(mktemp -d)
[[ -n ${IAHRL_KEEP_TMP:-} ]] || trap 'rm -rf "$tmp"' EXIT
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-97} ROS_LOCALHOST_ONLY=1
episodes=6

# command_timeout_s is 6 s so that the respawned container has loaded every component before the
# next episode starts (under ASan its load took 2 s). A start offered to a partly loaded stack is
# offered again, and drives the same episode (driving::EpisodeStarts); 6 s keeps that rare.
bringup() {  # $1: output directory of the metrics
  cat <<YAML
localhost_only: true
containers:
  - name: simulation
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: four_way, seed: 1000000, on_command_timeout: abort, command_timeout_s: 6.0,
                 wait_for_ego_readers: 3,
                 recover_timeout_s: 60.0}
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: $episodes, task: four_way, method: h_random, output_dir: "$1"}
  - name: drive
    respawn: true
    respawn_delay: 0.5
    respawn_max_retries: 1
    threads: 2
    wake: lazy
    components:
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor}
      - {plugin: imagination::FrenetImagination, name: imagination}
      - plugin: decision::RandomPolicy
        name: decision
        params: {mode: h_random, horizon_steps: 30, seed: 1}
      - plugin: control::PidController
        name: controller
        params_file: $src/components/control/params.yaml
YAML
}

# The same graph without a fault: the reference for the episodes before the kill.
mkdir -p "$tmp/ref"
bringup "$tmp/ref" > "$tmp/ref.yaml"
if ! timeout 240 "$iahrl" launch "$tmp/ref.yaml" > "$tmp/ref.log" 2>&1; then
  echo "FAIL: the graph without a fault did not finish"; tail -30 "$tmp/ref.log"; exit 1
fi

run_with_kill() {  # $1: attempt; prints the launch's exit status
  local out="$tmp/kill$1" victim="" lpid rc
  mkdir -p "$out"
  bringup "$out" > "$out.yaml"
  timeout 300 "$iahrl" launch "$out.yaml" > "$out.log" 2>&1 &
  lpid=$!
  # Kill the driving container a moment into episode 1 (episode 0 finished first).
  for _ in $(seq 600); do
    grep -q "\[/sim\]: episode 0 (seed" "$out.log" && break
    sleep 0.05
  done
  sleep 0.3
  victim=$(pgrep -f "container $out.yaml drive" | head -1)
  [[ -n $victim ]] && kill -KILL "$victim"
  wait $lpid
  rc=$?
  echo "$rc ${victim:-none}"
}

for attempt in 1 2; do
  read -r rc victim < <(run_with_kill $attempt)
  out="$tmp/kill$attempt"
  if [[ $victim == none ]]; then
    echo "FAIL: no driving container to kill"; tail -30 "$out.log"; exit 1
  fi
  verdict=$(/usr/bin/python3 - "$tmp/ref/four_way_h_random.json" "$out/four_way_h_random.json" \
    "$episodes" <<'PY'
import json, sys
try:
    ref = json.load(open(sys.argv[1]))["per_episode"]
    run = json.load(open(sys.argv[2]))
except (OSError, ValueError) as e:
    print("FAIL no results: %s" % e); sys.exit()
eps, n = run["per_episode"], int(sys.argv[3])
aborted = [i for i, e in enumerate(eps) if e["reason"] == "aborted"]
normal = {"success", "collision", "timeout", "off_route"}
if len(eps) != n:
    print("FAIL %d episodes, want %d" % (len(eps), n))
elif not aborted:
    print("MISSED")  # the kill landed between two episodes: nothing was in progress
elif len(aborted) != 1 or run.get("aborted") != 1:
    print("FAIL aborted episodes %s (summary says %s)" % (aborted, run.get("aborted")))
else:
    a = aborted[0]
    bad = [i for i, e in enumerate(eps) if i != a and e["reason"] not in normal]
    differ = [i for i in range(n) if i != a and (eps[i]["steps"], eps[i]["return"],
              eps[i]["reason"]) != (ref[i]["steps"], ref[i]["return"], ref[i]["reason"])]
    if eps[a]["success"] or eps[a]["steps"] <= 0:
        print("FAIL the aborted episode %d: %s" % (a, eps[a]))
    elif bad:
        print("FAIL episodes %s did not end normally" % bad)
    elif a == n - 1:
        print("FAIL the abort was the last episode: nothing ran after the respawn")
    elif differ:
        print("FAIL episodes %s differ from the run without the fault" % differ)
    elif [e["episode"] for e in eps] != list(range(n)):
        print("FAIL episode numbers %s" % [e["episode"] for e in eps])
    else:
        print("OK episode %d of %d aborted after %d steps; %d ran after the respawn; "
              "the other %d match the run without a fault" % (a, n, eps[a]["steps"], n - 1 - a, n - 1))
PY
  )
  if [[ $verdict == MISSED ]]; then
    echo "note: attempt $attempt's kill landed between two episodes; trying again"
    continue
  fi
  if [[ $rc -eq 0 && $verdict == OK* ]] && grep -q "container 'drive' failed (signal Killed)" "$out.log"; then
    echo "ok: ${verdict#OK }"
    exit 0
  fi
  echo "FAIL: exit $rc, ${verdict#FAIL }"; tail -40 "$out.log"; exit 1
done
echo "FAIL: both kills landed between episodes"
exit 1
