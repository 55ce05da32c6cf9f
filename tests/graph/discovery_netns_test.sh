#!/usr/bin/env bash
# ROS 2 Jazzy's discovery variables across two hosts: ROS_AUTOMATIC_DISCOVERY_RANGE (SUBNET,
# LOCALHOST, OFF) and ROS_STATIC_PEERS, honoured by containers and tools alike.
#
# Two hosts: network namespaces joined by a veth pair whose addresses exist only inside them
# (made here, removed on exit), multicast routed onto the veth. Host A launches the talker
# (bringup/talker_listener.yaml, /chatter); `iahrl topic echo /chatter` on host B (or on A) must
# print a message, or must not, as ROS 2's table of the two variables says (docs.ros.org, Jazzy,
# "Improved Dynamic Discovery"). Each case asserts on what the echo printed.
#
# usage: discovery_netns_test.sh IAHRL BRINGUP
# Exit 0 when every case passed, 1 on a failure, 77 (skipped) where namespaces cannot be made.
set -uo pipefail

iahrl=$1 bringup=$2
domain=${ROS_DOMAIN_ID:-43}
tag=$$
ns_a=iahrl_dn${tag}_a ns_b=iahrl_dn${tag}_b
veth_a=idn${tag}a veth_b=idn${tag}b
addr_a=198.18.15.1 addr_b=198.18.15.2
work=$(mktemp -d)
talker=""

skip() { echo "SKIP: $*"; exit 77; }
cleanup() {
  [[ -n $talker ]] && kill -9 "$talker" 2>/dev/null
  wait 2>/dev/null
  ip netns del "$ns_a" 2>/dev/null
  ip netns del "$ns_b" 2>/dev/null
  rm -rf "$work"
}

[[ $(id -u) -eq 0 ]] || skip "creating network namespaces needs root"
command -v ip >/dev/null || skip "no 'ip' command (Debian package iproute2, installed by tools/quickstart.sh)"
trap cleanup EXIT
ip netns add "$ns_a" 2>"$work/netns.err" || skip "cannot create a network namespace: $(cat "$work/netns.err")"
ip netns add "$ns_b" || skip "cannot create a second network namespace"
ip link add "$veth_a" netns "$ns_a" type veth peer name "$veth_b" netns "$ns_b" ||
  skip "cannot create a veth pair"
ip -n "$ns_a" addr add $addr_a/24 dev "$veth_a" || skip "cannot address the veth in $ns_a"
ip -n "$ns_b" addr add $addr_b/24 dev "$veth_b" || skip "cannot address the veth in $ns_b"
for side in a b; do
  ns_var=ns_$side veth_var=veth_$side
  ip -n "${!ns_var}" link set lo up || skip "cannot bring up lo in ${!ns_var}"
  ip -n "${!ns_var}" link set "${!veth_var}" up || skip "cannot bring up the veth in ${!ns_var}"
  ip -n "${!ns_var}" route add 224.0.0.0/4 dev "${!veth_var}" || skip "cannot route multicast"
done

# A host's command line: nothing of ctest's own discovery settings, this test's domain, and the
# case's variables. Run as a simple command ("${cmd[@]}"), so that $! is the program's own pid.
host_cmd() {  # host_cmd NS VAR=VALUE...: sets cmd to the prefix of a command on that host
  local ns=$1
  shift
  cmd=(ip netns exec "$ns" env -u ROS_LOCALHOST_ONLY -u ROS_AUTOMATIC_DISCOVERY_RANGE
       -u ROS_STATIC_PEERS ROS_DOMAIN_ID="$domain" "$@")
}

failed=0
# case NAME WANT TALKER_VARS ECHO_NS ECHO_VARS [echo_first]: the talker on host A with
# TALKER_VARS (space separated, "-" for none), `topic echo` in ECHO_NS with ECHO_VARS, started 1 s
# after the talker (echo_first: 3 s before it); WANT is "yes" (a message must arrive) or "no"
# (none may, within 6 s).
run_case() {
  local name=$1 want=$2 tvars=() evars=() ens=$4
  [[ $3 != - ]] && read -ra tvars <<<"$3"
  [[ $5 != - ]] && read -ra evars <<<"$5"
  local timeout=6 echo_pid=""
  [[ $want == yes ]] && timeout=20
  if [[ ${6:-} == echo_first ]]; then  # the echo runs 3 s before the talker starts
    host_cmd "$ens" "${evars[@]}"
    "${cmd[@]}" "$iahrl" topic echo /chatter --count 1 --timeout $((timeout + 3)) \
      >"$work/$name.echo" 2>&1 &
    echo_pid=$!
    sleep 3
  fi
  host_cmd "$ns_a" "${tvars[@]}"
  "${cmd[@]}" "$iahrl" launch "$bringup" --set listener.expect=0 --set talker.rate_hz=20 \
    >"$work/$name.talker" 2>&1 &
  talker=$!
  if [[ -n $echo_pid ]]; then
    wait "$echo_pid"
  else
    sleep 1
    host_cmd "$ens" "${evars[@]}"
    "${cmd[@]}" "$iahrl" topic echo /chatter --count 1 --timeout $timeout >"$work/$name.echo" 2>&1
  fi
  if ! kill -0 "$talker" 2>/dev/null; then
    echo "FAIL $name: the talker stopped"; tail -5 "$work/$name.talker"; failed=1
  fi
  kill -INT "$talker" 2>/dev/null
  wait "$talker" 2>/dev/null
  talker=""
  local got=no
  grep -q "hello world" "$work/$name.echo" && got=yes
  if [[ $got == "$want" ]]; then
    echo "ok   $name: $([[ $got == yes ]] && echo received || echo nothing received, as it should)"
  else
    echo "FAIL $name: wanted '$want', got '$got'"; cat "$work/$name.echo"; failed=1
  fi
}

# The default (SUBNET): multicast discovery across the link ...
run_case subnet yes - "$ns_b" -
# ... and with a static peer besides on both sides (ones nobody answers at): their multicast
# announcements stay (a static peer replaces Fast DDS's default initial peer, the group).
run_case subnet_with_static_peer yes "ROS_STATIC_PEERS=198.18.15.99" "$ns_b" \
  "ROS_STATIC_PEERS=198.18.15.98"
# LOCALHOST keeps the talker on its host's loopback: host B hears nothing of it ...
run_case localhost_from_other_host no "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" "$ns_b" -
# ... while a participant on the same host finds it.
run_case localhost_same_host yes "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" "$ns_a" -
# A static peer reaches across: the LOCALHOST talker announces itself to host B ...
run_case localhost_static_peer yes \
  "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS=$addr_b" "$ns_b" -
# ... and a LOCALHOST echo with host A as its static peer finds a SUBNET talker there.
run_case echo_static_peer yes - "$ns_b" "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS=$addr_a"
# With multicast off on both sides, one side naming the other suffices ...
run_case one_side_names_peer yes \
  "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS=$addr_b" "$ns_b" \
  "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST"
# ... and so does each naming the other.
run_case static_peers_both yes "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS=$addr_b" \
  "$ns_b" "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS=$addr_a"
# ... in either order: the talker starting 3 s after the echo (with Fast DDS's own unicast
# locators, a participant that joined later never sent its user traffic to one that was there
# first; each now announces its interfaces' addresses).
run_case static_peers_talker_later yes \
  "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS=$addr_b" \
  "$ns_b" "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS=$addr_a" echo_first
run_case subnet_talker_later yes - "$ns_b" - echo_first
# OFF: nobody, not even on the same host, and static peers do not change that (with a warning).
run_case off_same_host no "ROS_AUTOMATIC_DISCOVERY_RANGE=OFF" "$ns_a" -
run_case off_static_peer no "ROS_AUTOMATIC_DISCOVERY_RANGE=OFF ROS_STATIC_PEERS=$addr_b" \
  "$ns_b" "ROS_STATIC_PEERS=$addr_a"
grep -q "ROS_STATIC_PEERS is ignored" "$work/off_static_peer.talker" &&
  echo "ok   off_static_peer: the talker said its static peers are ignored" ||
  { echo "FAIL off_static_peer: no warning about the ignored static peers"; failed=1; }
# Humble's ROS_LOCALHOST_ONLY=1 is LOCALHOST, whatever the range says.
run_case localhost_only_alias no "ROS_LOCALHOST_ONLY=1 ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET" "$ns_b" -
# A range nobody knows is an error naming it.
host_cmd "$ns_a" ROS_AUTOMATIC_DISCOVERY_RANGE=WIDE
if "${cmd[@]}" "$iahrl" topic list >"$work/bad.out" 2>&1; then
  echo "FAIL bad_range: accepted"; failed=1
elif grep -q "ROS_AUTOMATIC_DISCOVERY_RANGE='WIDE'" "$work/bad.out"; then
  echo "ok   bad_range: $(head -1 "$work/bad.out")"
else
  echo "FAIL bad_range: $(cat "$work/bad.out")"; failed=1
fi
exit $failed
