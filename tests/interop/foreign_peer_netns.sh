#!/usr/bin/env bash
# Foreign ROS 2 peers on another host must not stop a container (the crash of issue 14).
#
# Two hosts: network namespaces joined by a veth pair whose addresses exist only inside them
# (made here, removed on exit). Host A runs our container with default transports (multicast
# discovery, not localhost-only); host B runs Cyclone DDS participants configured as ROS 2
# Jazzy's rmw_cyclonedds_cpp configures Cyclone by default (multicast on, participant index
# auto), two of them, as `ros2 topic echo` and the ros2 daemon are. Each case asserts on data:
# the samples arrived, and the container is still running (or ended by its own success).
#
#   forward  our talker's loaned Ping (reliable, then best effort) to two Cyclone readers
#   reverse  a Cyclone writer's Ping to our listener (reliable, then best effort), beside a
#            second Cyclone participant reading our pings
# plus one forward case with Cyclone's bare default configuration, and
#   hostile  while our talker streams: hand-made malformed participant announcements from host
#            B (tests/interop/malformed_discovery.py), and a Cyclone reader killed -9 while a
#            reliable stream to it is under way; then a fresh Cyclone reader must still get
#            every ping, and the container must still be running
#
# usage: foreign_peer_netns.sh IAHRL CYCLONE_PEER BRINGUP
# Exit 0 when every case passed, 1 on a failure, 77 (skipped) where namespaces cannot be made.
set -uo pipefail

iahrl=$1 peer=$2 bringup=$3
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
domain=${IAHRL_TEST_DOMAIN:-42}
tag=$$
ns_a=iahrl_fp${tag}_a ns_b=iahrl_fp${tag}_b
veth_a=ifp${tag}a veth_b=ifp${tag}b
work=$(mktemp -d)
pids=()

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; failed=1; }

cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  wait 2>/dev/null
  ip netns del "$ns_a" 2>/dev/null
  ip netns del "$ns_b" 2>/dev/null
  rm -rf "$work"
}

# 1. Two hosts. Addresses from 198.18.0.0/15 (reserved for benchmarking networks), only inside
#    the namespaces; multicast routed onto the veth.
[[ $(id -u) -eq 0 ]] || skip "creating network namespaces needs root"
command -v ip >/dev/null || skip "no 'ip' command (Debian package iproute2, installed by tools/quickstart.sh)"
ip netns add "$ns_a" 2>"$work/netns.err" || skip "cannot create a network namespace: $(cat "$work/netns.err")"
trap cleanup EXIT
ip netns add "$ns_b" || skip "cannot create a second network namespace"
ip link add "$veth_a" netns "$ns_a" type veth peer name "$veth_b" netns "$ns_b" ||
  skip "cannot create a veth pair"
ip -n "$ns_a" addr add 198.18.14.1/24 dev "$veth_a"
ip -n "$ns_b" addr add 198.18.14.2/24 dev "$veth_b"
for side in a b; do
  ns_var=ns_$side veth_var=veth_$side
  ip -n "${!ns_var}" link set lo up
  ip -n "${!ns_var}" link set "${!veth_var}" up
  ip -n "${!ns_var}" route add 224.0.0.0/4 dev "${!veth_var}"
done

# Commands on a host are simple commands (no function or subshell around them), so that $! is the
# program's own pid and a signal reaches it.
unrestricted=(env -u ROS_LOCALHOST_ONLY -u ROS_AUTOMATIC_DISCOVERY_RANGE ROS_DOMAIN_ID="$domain")

failed=0

# A container on host A, in the background; sets $container.
start_container() {
  local log=$1
  shift
  ip netns exec "$ns_a" "${unrestricted[@]}" "$iahrl" launch "$bringup" "$@" >"$log" 2>&1 &
  container=$!
  pids+=("$container")
}

# True when the container's log shows the abort or any failure.
container_failed() { grep -E "Assertion|Aborted|failed \(" "$1" >/dev/null; }

# forward NAME NETWORK RELIABILITY: our pings to two Cyclone readers on host B.
forward() {
  local name=$1 network=$2 reliability=$3 log="$work/$1.log" be=()
  [[ $reliability == best_effort ]] && be=(--best-effort)
  start_container "$log" --set listener.expect=0 --set talker.rate_hz=50 \
    --set talker.ping_reliability="$reliability" --set listener.ping_reliability="$reliability"
  sleep 1
  ip netns exec "$ns_b" "$peer" read --ros-graph --network "$network" "${be[@]}" --domain "$domain" \
    --topic rt/ping --count 40 --timeout-s 20 >"$work/$name.r1" 2>&1 &
  local r1=$!
  pids+=("$r1")
  sleep 0.3
  ip netns exec "$ns_b" "$peer" read --ros-graph --network "$network" "${be[@]}" --domain "$domain" \
    --topic rt/ping --count 40 --timeout-s 20 >"$work/$name.r2" 2>&1
  local rc2=$?
  wait "$r1"
  local rc1=$?
  sleep 0.5
  if ! kill -0 "$container" 2>/dev/null || container_failed "$log"; then
    fail "$name: the container died while Cyclone readers matched"
    grep -v INFO "$log" | tail -5
  fi
  [[ $rc1 -eq 0 ]] || fail "$name: first Cyclone reader: $(cat "$work/$name.r1")"
  [[ $rc2 -eq 0 ]] || fail "$name: second Cyclone reader: $(cat "$work/$name.r2")"
  kill -TERM "$container" 2>/dev/null
  wait "$container"
  echo "$name: $(tail -n1 "$work/$name.r1"); $(tail -n1 "$work/$name.r2")"
}

# reverse NAME RELIABILITY: a Cyclone writer's pings to our listener (which stops the container
# with exit 0 once it heard 30; a best-effort writer loses what it sends before both sides have
# matched, so it sends for 5 s), beside a second Cyclone participant reading our talker.
reverse() {
  local name=$1 reliability=$2 log="$work/$1.log" be=()
  [[ $reliability == best_effort ]] && be=(--best-effort)
  start_container "$log" --set talker.count=1 --set listener.expect=31 \
    --set talker.ping_reliability="$reliability" --set listener.ping_reliability="$reliability"
  sleep 1
  ip netns exec "$ns_b" "$peer" read --ros-graph --network ros2 "${be[@]}" --domain "$domain" --topic rt/ping \
    --count 1000 --timeout-s 20 >"$work/$name.r" 2>&1 &
  pids+=("$!")
  sleep 0.3
  ip netns exec "$ns_b" "$peer" write --ros-graph --network ros2 "${be[@]}" --domain "$domain" --topic rt/ping \
    --count 250 --rate-hz 50 --timeout-s 20 >"$work/$name.w" 2>&1 &
  local w=$!
  pids+=("$w")
  local waited=0
  while kill -0 "$container" 2>/dev/null && ((waited < 300)); do
    sleep 0.1
    waited=$((waited + 1))
  done
  if kill -0 "$container" 2>/dev/null; then
    fail "$name: the listener did not hear 30 Cyclone pings within 30 s"
    kill -TERM "$container"
  fi
  wait "$container"
  local rc=$?
  if [[ $rc -ne 0 ]] || container_failed "$log"; then
    fail "$name: the container ended with $rc"
    grep -v INFO "$log" | tail -5
  fi
  kill "$w" 2>/dev/null
  echo "$name: container exit $rc, $(grep -c 'ping [0-9]* after' "$log") pings heard"
}

# hostile: malformed discovery data and a reader that vanishes mid-send.
hostile() {
  local name=hostile log="$work/hostile.log"
  local t0=$SECONDS
  start_container "$log" --set listener.expect=0 --set talker.rate_hz=100
  sleep 1
  ip netns exec "$ns_b" "$peer" read --ros-graph --network ros2 --domain "$domain" \
    --topic rt/ping --count 100000 --timeout-s 30 >/dev/null 2>&1 &
  local doomed=$!
  pids+=("$doomed")
  ip netns exec "$ns_b" /usr/bin/python3 "$here/malformed_discovery.py" "$domain" 198.18.14.1 \
    >"$work/hostile.sent" 2>&1 || fail "$name: malformed_discovery.py failed: $(cat "$work/hostile.sent")"
  sleep 1
  kill -9 "$doomed"
  sleep 0.5
  ip netns exec "$ns_b" "$peer" read --ros-graph --network ros2 --domain "$domain" \
    --topic rt/ping --count 100 --timeout-s 40 >"$work/hostile.r" 2>&1 ||
    fail "$name: a fresh Cyclone reader: $(cat "$work/hostile.r")"
  if ! kill -0 "$container" 2>/dev/null || container_failed "$log"; then
    fail "$name: the container died"
    grep -v INFO "$log" | tail -5
  fi
  kill -TERM "$container" 2>/dev/null
  wait "$container"
  # The talker's timer must have kept its pace: a send that blocks (a socket whose buffer fills
  # with datagrams for hosts that never answer ARP) would stall the whole container.
  local published elapsed
  published=$(grep -c 'published hello world' "$log")
  elapsed=$((SECONDS - t0))
  if ((published * 10 < elapsed * 100 * 6)); then
    fail "$name: the talker published $published times in ${elapsed} s at 100 Hz: the container stalled"
  fi
  echo "$name: $(grep -c '^sent' "$work/hostile.sent") malformed cases sent, a reader killed" \
    "mid-stream; the talker published $published times in ${elapsed} s; then" \
    "$(tail -n1 "$work/hostile.r")"
}

# 2. The cases.
forward forward_reliable ros2 reliable
forward forward_best_effort ros2 best_effort
forward forward_cyclone_default default reliable
reverse reverse_reliable reliable
reverse reverse_best_effort best_effort
hostile

if [[ $failed -ne 0 ]]; then
  echo "foreign peers: FAILED"
  exit 1
fi
echo "foreign peers: all cases passed"
