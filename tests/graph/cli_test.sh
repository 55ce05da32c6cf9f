#!/usr/bin/env bash
# The CLI against a live demo graph: node/topic list, echo, hz, --dot through Graphviz, Ctrl-C.
# usage: cli_test.sh IAHRL SOURCE_DIR   (ROS_DOMAIN_ID and ROS_LOCALHOST_ONLY come from ctest)
set -u
iahrl=$1 src=$2
fail=0
check() {  # check NAME COMMAND... : runs, shows output on failure
  local name=$1; shift
  local out
  if out=$("$@" 2>&1); then echo "ok: $name"; else echo "FAIL: $name"; echo "$out" | tail -20; fail=1; fi
}

# Shared-memory port files of this domain (Fast DDS: fastrtps_port<N>), to check cleanup; files
# a crashed earlier run left behind do not count.
d=${ROS_DOMAIN_ID:-0}
shm_of_domain() { ls /dev/shm 2>/dev/null | sed -n 's/^fastrtps_port\([0-9]*\)$/\1/p' |
  awk -v lo=$((7400 + 250 * d)) -v hi=$((7400 + 250 * d + 249)) '$1 >= lo && $1 <= hi' | sort; }
shm_before=$(shm_of_domain)

# 1. A container cleans up its shared memory on Ctrl-C (checked with no other process on the
#    domain: a peer that sent to its ports may keep them open longer).
"$iahrl" launch "$src/bringup/talker_listener.yaml" --set listener.expect=0 > shm.log 2>&1 &
pid=$!
sleep 2
[[ "$(shm_of_domain)" != "$shm_before" ]] && echo "ok: the running graph holds shared-memory ports" ||
  echo "note: no shared-memory port files seen while running"
kill -INT $pid
wait $pid
if [[ "$(shm_of_domain)" == "$shm_before" ]]; then echo "ok: no /dev/shm port files left after Ctrl-C"; else
  echo "FAIL: /dev/shm port files left: $(comm -13 <(echo "$shm_before") <(shm_of_domain))"; fail=1; fi

# 2. Introspection of a live graph.
"$iahrl" launch "$src/bringup/talker_listener.yaml" --set listener.expect=0 > launch.log 2>&1 &
pid=$!
sleep 2

check "node list shows both components" bash -c \
  "nodes=\$('$iahrl' node list --wait 4); echo \"\$nodes\"; grep -qx /talker <<<\"\$nodes\" && grep -qx /listener <<<\"\$nodes\""
check "topic list -t shows names and ROS types" bash -c \
  "'$iahrl' topic list -t --wait 4 | tee /dev/stderr | grep -qxF '/chatter [std_msgs/msg/String]'"
check "topic echo decodes std_msgs/String" bash -c \
  "'$iahrl' topic echo /chatter --count 2 --timeout 10 | tee /dev/stderr | grep -q \"^data: 'hello world: \""
check "topic echo decodes a plain iahrl message" bash -c \
  "'$iahrl' topic echo /ping --count 1 --timeout 10 | tee /dev/stderr | grep -q '^seq: '"
check "topic hz measures the talker's 20 Hz" bash -c \
  "'$iahrl' topic hz /chatter --duration 3 | tee /dev/stderr | grep -qE 'average rate: (19|20|21)\.'"
check "param list shows the talker's parameters" bash -c \
  "'$iahrl' param list /talker | tee /dev/stderr | grep -qx '  rate_hz'"
check "param get prints the value in effect" bash -c \
  "'$iahrl' param get /talker rate_hz | tee /dev/stderr | grep -qx 'Double value is: 20.0'"
check "param set of a read-only parameter is refused with the reason" bash -c \
  "! '$iahrl' param set /talker rate_hz 5 2>&1 | tee /dev/stderr | grep -q 'Set parameter successful' && \
   '$iahrl' param set /talker rate_hz 5 2>&1 | grep -q 'read-only'"
check "param set of a live parameter changes what the talker publishes" bash -c \
  "'$iahrl' param set /talker text bonjour | grep -qx 'Set parameter successful' && \
   '$iahrl' topic echo /chatter --count 2 --timeout 10 | tee /dev/stderr | grep -q \"^data: 'bonjour: \""
check "param get of an unknown node fails clearly" bash -c \
  "'$iahrl' param get /nobody x --timeout 1 2>&1 | tee /dev/stderr | grep -q 'is /nobody running'"
check "graph --dot renders with Graphviz" bash -c \
  "'$iahrl' graph '$src/bringup/talker_listener.yaml' --dot | dot -Tsvg | grep -q '<svg'"

kill -INT $pid
wait $pid
rc=$?
if [[ $rc -eq 0 ]]; then echo "ok: Ctrl-C stops the launch with exit 0"; else
  echo "FAIL: launch exited $rc after SIGINT"; cat launch.log | tail -20; fail=1; fi
grep -q "^\[demo\] " launch.log && echo "ok: output is prefixed with the container name" || {
  echo "FAIL: no [demo] prefix"; fail=1; }

# 2b. An echo that stops after its samples while more keep coming (a 1 kHz talker) exits cleanly:
#     its reader goes before its listener, so no sample reaches a listener that has gone (that
#     race was a SEGV in Fast DDS's receive thread under ASan: 14 of 20 echoes crashed at 1 kHz).
"$iahrl" launch "$src/bringup/talker_listener.yaml" --set listener.expect=0 --set talker.rate_hz=1000 \
  > fast.log 2>&1 &
pid=$!
sleep 2
check "10 echoes of a 1 kHz topic, each ending after one sample, exit cleanly" bash -c \
  "for i in \$(seq 10); do '$iahrl' topic echo /chatter --count 1 --timeout 10 > /dev/null || exit 1; done"
check "... and so does topic hz" bash -c "'$iahrl' topic hz /chatter --duration 1 > /dev/null"
kill -INT $pid
wait $pid
rc=$?
if [[ $rc -eq 0 ]]; then echo "ok: the 1 kHz graph stops with exit 0"; else
  echo "FAIL: the 1 kHz graph exited $rc after SIGINT"; tail -20 fast.log; fail=1; fi

check "an invalid bringup is rejected before anything starts" bash -c \
  "! '$iahrl' graph '$src/tests/graph/bringup_corpus/unknown_key.yaml' --check 2>&1 | grep -q 'did you mean'; \
   '$iahrl' launch '$src/tests/graph/bringup_corpus/unknown_key.yaml'; test \$? -eq 2"
# 3. Supervised containers (respawn). A container that keeps failing is started again
#    respawn_max_retries times, while the other container runs on; then the launch fails.
tmp=$(mktemp -d)
cat > "$tmp/respawn_bad.yaml" <<'YAML'
localhost_only: true
containers:
  - name: talk
    components:
      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0, count: 0}}
  - name: bad
    respawn: true
    respawn_delay: 0.2
    respawn_max_retries: 2
    components:
      - {plugin: demo::Thrower, name: thrower, params: {where: timer}}
YAML
timeout 60 "$iahrl" launch "$tmp/respawn_bad.yaml" > respawn_bad.log 2>&1
rc=$?
starts=$(grep -c "starting container 'bad' again" respawn_bad.log)
if [[ $rc -eq 1 && $starts -eq 2 ]] && grep -q "restart 2 of 2" respawn_bad.log &&
  grep -q "no respawn left" respawn_bad.log; then
  echo "ok: a failing container is respawned twice (respawn_max_retries: 2), then the launch fails"
else
  echo "FAIL: respawn_bad: exit $rc, $starts restarts"; tail -20 respawn_bad.log; fail=1
fi
# the talker's container lived through the restarts: it published after the last one
if awk '/restart 2 of 2/ {seen=1} seen && /\[talk\].*published/ {found=1} END {exit !found}' \
  respawn_bad.log; then
  echo "ok: the other container runs on while one is respawned"
else
  echo "FAIL: the talker stopped with the failing container"; fail=1
fi

# A container killed with SIGKILL comes back and finishes the graph's work (the listener hears
# its 20 pings from the talker in the other container): the launch ends with exit 0.
cat > "$tmp/respawn_kill.yaml" <<'YAML'
localhost_only: true
containers:
  - name: talk
    components:
      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0, count: 0}}
  - name: listen
    respawn: true
    components:
      - {plugin: demo::Listener, name: listener, params: {expect: 20}}
YAML
timeout 60 "$iahrl" launch "$tmp/respawn_kill.yaml" > respawn_kill.log 2>&1 &
lpid=$!
sleep 0.5
victim=""
for _ in $(seq 50); do
  victim=$(pgrep -f "container $tmp/respawn_kill.yaml listen" | head -1)
  [[ -n $victim ]] && break
  sleep 0.1
done
[[ -n $victim ]] && kill -KILL "$victim"
wait $lpid
rc=$?
if [[ -n $victim && $rc -eq 0 ]] && grep -q "container 'listen' failed (signal Killed); respawn" respawn_kill.log &&
  grep -q "received all 20 pings; done" respawn_kill.log; then
  echo "ok: a container killed with SIGKILL is respawned and the graph finishes (exit 0)"
else
  echo "FAIL: respawn_kill: victim '$victim', exit $rc"; tail -20 respawn_kill.log; fail=1
fi
check "respawn keys are checked" bash -c \
  "printf 'containers:\n  - name: c\n    respawn_delay: -1\n    components: [{plugin: demo::Talker, name: t, params: {rate_hz: 1.0}}]\n' > '$tmp/bad_keys.yaml'; \
   '$iahrl' graph '$tmp/bad_keys.yaml' --check 2>&1 | grep -q \"'respawn_delay' must be in\""
rm -rf "$tmp"
exit $fail
