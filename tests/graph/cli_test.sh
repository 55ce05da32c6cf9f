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

check "an invalid bringup is rejected before anything starts" bash -c \
  "! '$iahrl' graph '$src/tests/graph/bringup_corpus/unknown_key.yaml' --check 2>&1 | grep -q 'did you mean'; \
   '$iahrl' launch '$src/tests/graph/bringup_corpus/unknown_key.yaml'; test \$? -eq 2"
exit $fail
