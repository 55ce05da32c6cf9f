#!/usr/bin/env bash
# The driving stack under DDS Security (Enforce), in two containers with enclaves of their own
# and the least-privilege permissions `iahrl security generate_policy` writes for them:
#   - it drives full episodes, the same step for step and return for return as the same graph
#     without security (security changes the transport, not the result);
#   - `iahrl bag record --enclave /recorder` (permissions for every topic) records the graph's
#     topics; one with the enclave /limited, granted only /sim/step, records /sim/step and none
#     of the others (it says which it could not subscribe); one without security records none;
#   - `iahrl topic echo --enclave /recorder` prints a /sim/step sample; without security it
#     receives nothing before its timeout.
# Every refusal is asserted on what the outsider wrote down (its bag, its output), not on a log.
# Usage: secure_stack_test.sh BUILD_DIR   (ROS_DOMAIN_ID and ROS_LOCALHOST_ONLY come from ctest)
set -uo pipefail
build=$(cd "$1" && pwd)
iahrl="$build/bin/iahrl"
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done
  wait 2>/dev/null
  [[ -n ${IAHRL_KEEP_TMP:-} ]] || rm -rf "$tmp"
}
trap cleanup EXIT
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-96} ROS_LOCALHOST_ONLY=1
# Three episodes: the bridge waits for its own topics' readers, but a recorder's readers of the
# driving container's topics match (after their own security handshake) on their own time.
episodes=3
unset ROS_SECURITY_ENABLE ROS_SECURITY_KEYSTORE ROS_SECURITY_STRATEGY ROS_SECURITY_ENCLAVE_OVERRIDE
fail=0
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }
# "${secure[@]}" COMMAND...: runs it with security enforced on this test's keystore (through env,
# so that a command started in the background is the process $! names)
secure=(env ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE="$tmp/ks")
# count BAG TOPIC: the bag's message count on TOPIC ("none" when it has no such topic)
count() {
  local c
  c=$("$iahrl" bag info "$1" 2>/dev/null | sed -n "s#.*Topic: $2 | .*Count: \([0-9]*\) .*#\1#p")
  echo "${c:-none}"
}

bringup() {  # $1: output directory of the metrics, $2 and $3: the readers /sim/ego and /sim/step wait for
  cat <<YAML
localhost_only: true
containers:
  - name: simulation
    enclave: /sim
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: four_way, seed: 1000000, wait_for_ego_readers: $2, wait_for_readers: $3}
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: $episodes, task: four_way, method: h_random, output_dir: "$1"}
  - name: drive
    enclave: /drive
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

# The reference: the same graph, no security.
bringup "$tmp/plain" 3 1 > "$tmp/plain.yaml"
if ! timeout 180 "$iahrl" launch "$tmp/plain.yaml" > "$tmp/plain.log" 2>&1; then
  echo "FAIL: the graph without security did not finish"; tail -30 "$tmp/plain.log"; exit 1
fi

# The keystore: an enclave per container with the bringup's least privilege, /recorder with
# every topic, /limited with /sim/step only.
# The episode starts when /sim/ego and /sim/step have every reader they will have: the stack's
# three and the /recorder's bag on /sim/ego (/limited may not read it, the unsecured recorder
# cannot); the metrics, both permitted bags and the secure echo on /sim/step.
bringup "$tmp/secure" 4 4 > "$tmp/secure.yaml"
{
  "$iahrl" security create_keystore "$tmp/ks" &&
    for e in /sim /drive /recorder /limited; do "$iahrl" security create_enclave "$tmp/ks" $e; done &&
    "$iahrl" security generate_policy "$tmp/secure.yaml" > "$tmp/policy.xml" &&
    "$iahrl" security create_permission "$tmp/ks" /sim "$tmp/policy.xml" &&
    "$iahrl" security create_permission "$tmp/ks" /drive "$tmp/policy.xml" &&
    cat > "$tmp/limited.xml" <<'XML' &&
<?xml version="1.0" encoding="UTF-8"?>
<policy version="0.2.0">
  <enclaves>
    <enclave path="/limited">
      <profiles>
        <profile ns="/" node="iahrl_bag_recorder">
          <topics subscribe="ALLOW"><topic>/sim/step</topic></topics>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
XML
    "$iahrl" security create_permission "$tmp/ks" /limited "$tmp/limited.xml"
} > "$tmp/keystore.log" 2>&1 || { echo "FAIL: making the keystore"; cat "$tmp/keystore.log"; exit 1; }
ok "keystore with enclaves $("$iahrl" security list_enclaves "$tmp/ks" | tr '\n' ' ')"
"${secure[@]}" "$iahrl" graph "$tmp/secure.yaml" --check > "$tmp/check.log" 2>&1 &&
  ok "the secure bringup checks under Enforce" || { bad "graph --check"; cat "$tmp/check.log"; }

# The recorders and echoes join first, then the secure graph runs its episode.
"${secure[@]}" "$iahrl" bag record "$tmp/bag_full" --enclave /recorder > "$tmp/rec_full.log" 2>&1 &
pids+=($!)
"${secure[@]}" "$iahrl" bag record "$tmp/bag_limited" --enclave /limited > "$tmp/rec_limited.log" 2>&1 &
pids+=($!)
"$iahrl" bag record "$tmp/bag_open" > "$tmp/rec_open.log" 2>&1 &
pids+=($!)
"${secure[@]}" "$iahrl" topic echo /sim/step --enclave /recorder --count 1 --timeout 120 \
  > "$tmp/echo_secure.txt" 2>&1 &
echo_secure=$!
"$iahrl" topic echo /sim/step --count 1 --timeout 30 > "$tmp/echo_open.txt" 2>&1 &
echo_open=$!
# The driving container first; the simulation only once both bags have met its topics (a
# bag's readers match another container's writers after their own security handshake, on
# their own time): the recording assertions below then do not depend on that time.
"${secure[@]}" "$iahrl" container "$tmp/secure.yaml" drive > "$tmp/secure_drive.log" 2>&1 &
drive=$!
pids+=($drive)
met=no
for _ in $(seq 600); do
  if grep -q "recording /control/command" "$tmp/rec_full.log" &&
    grep -q "/control/command: not recorded" "$tmp/rec_limited.log"; then
    met=yes; break
  fi
  sleep 0.1
done
[[ $met == yes ]] || bad "within 60 s the bags did not meet the driving container's topics"
if "${secure[@]}" timeout 180 "$iahrl" container "$tmp/secure.yaml" simulation \
  > "$tmp/secure.log" 2>&1; then
  ok "the secure graph ran to its end"
else
  bad "the secure graph failed"; tail -30 "$tmp/secure.log"; tail -10 "$tmp/secure_drive.log"
fi
sleep 1
for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done
for p in "${pids[@]}"; do wait "$p"; done
pids=()
wait $echo_secure
wait $echo_open

# The episode, against the one without security.
verdict=$(/usr/bin/python3 - "$tmp/plain/four_way_h_random.json" "$tmp/secure/four_way_h_random.json" <<'PY'
import json, sys
try:
    ref = json.load(open(sys.argv[1]))["per_episode"]
    run = json.load(open(sys.argv[2]))["per_episode"]
except (OSError, ValueError, KeyError) as e:
    print("FAIL no results: %s" % e); sys.exit()
key = lambda e: (e["steps"], e["return"], e["reason"])
if len(run) != 3 or any(e["reason"] not in {"success", "collision", "timeout", "off_route"}
                        for e in run):
    print("FAIL the secure run's episodes: %s" % run)
elif list(map(key, run)) != list(map(key, ref)):
    print("FAIL secure %s, without security %s" % (list(map(key, run)), list(map(key, ref))))
else:
    print("OK 3 full episodes (%s), as without security" %
          ", ".join("%d steps, return %.3f, %s" % key(e) for e in run))
PY
)
[[ $verdict == OK* ]] && ok "${verdict#OK }" || bad "${verdict#FAIL }"

# What each recorder got.
full_topics="/sim/step /sim/ego /control/command /decision/behavior /imagination/behaviors"
for t in $full_topics; do
  c=$(count "$tmp/bag_full" "$t")
  [[ $c != none && $c -gt 0 ]] && ok "/recorder recorded $t ($c)" || bad "/recorder on $t: $c"
done
c=$(count "$tmp/bag_limited" /sim/step)
[[ $c != none && $c -gt 0 ]] && ok "/limited recorded /sim/step ($c)" || bad "/limited on /sim/step: $c"
for t in /sim/ego /control/command /decision/behavior /imagination/behaviors /clock; do
  c=$(count "$tmp/bag_limited" "$t")
  [[ $c == none ]] && ok "/limited has no $t" || bad "/limited recorded $t ($c)"
done
grep -q "/control/command: not recorded: cannot create a serialized reader" "$tmp/rec_limited.log" &&
  ok "/limited says it could not subscribe /control/command" ||
  { bad "/limited did not report the refused topic"; tail -20 "$tmp/rec_limited.log"; }
for t in $full_topics /clock; do
  c=$(count "$tmp/bag_open" "$t")
  [[ $c == none ]] && ok "the recorder without security has no $t" || bad "unsecured recorded $t ($c)"
done
"$iahrl" bag info "$tmp/bag_open" > /dev/null 2>&1 && ok "the unsecured bag is intact" ||
  bad "the unsecured recorder wrote no bag"

# The echoes.
grep -q "episode_steps:" "$tmp/echo_secure.txt" && ok "topic echo --enclave /recorder printed a /sim/step" ||
  { bad "secure topic echo"; cat "$tmp/echo_secure.txt"; }
if grep -q "episode_steps:" "$tmp/echo_open.txt"; then
  bad "topic echo without security received /sim/step"; cat "$tmp/echo_open.txt"
else
  ok "topic echo without security received nothing"
fi
exit $fail
