#!/usr/bin/env bash
# Distributed training (bringup/train/three_way_iahrl_distributed.yaml: one learner container, two
# actor containers, each with its own SUMO), short settings.
#
# 1. Faults, on this host (`iahrl launch`, every container `respawn: true`):
#    - an actor killed (SIGKILL) once both have joined and the learner has checkpointed: the
#      launcher restarts it, the learner meets it again (a new writer) and it acts with the
#      learner's newest parameters (a version above 0);
#    - then the learner killed: the actors act on with the last policy; the restarted learner
#      resumes from its checkpoint, counts the transitions it never learnt as lost (the gaps in
#      each actor's sequence since the checkpoint), and the actors take its parameters ("a new
#      learner"). (The actors' own count of transitions sent with no learner matched misses
#      those sent while DDS still matched the killed learner, until its lease expired.)
#    - the run ends when the learner has its environment steps (exit 0).
#    Each check looks only at what the log says after the fault.
# 2. Two hosts (skipped, exit 77, where network namespaces cannot be made): the learner in one
#    network namespace, both actors in another, joined by a veth pair whose addresses exist only
#    inside them, discovery by ROS_STATIC_PEERS with the range LOCALHOST (each side names the
#    other, as where multicast does not cross the network); each container
#    started with `iahrl container FILE NAME`. Training progresses across the link: the learner
#    updates on both actors' transitions and the actors take a policy version above 0.
#
# usage: distributed_test.sh IAHRL SOURCE_DIR
set -uo pipefail
iahrl=$1 src=$2
bringup=$src/bringup/train/three_way_iahrl_distributed.yaml
work=$(mktemp -d)
domain=${ROS_DOMAIN_ID:-44}
tag=$$
ns_a=iahrl_dt${tag}_a ns_b=iahrl_dt${tag}_b
veth_a=idt${tag}a veth_b=idt${tag}b
addr_a=198.18.16.1 addr_b=198.18.16.2
pids=()
cleanup() {
  local kids
  for p in "${pids[@]}"; do  # the launcher first (it would respawn its children), then them
    kids=$(pgrep -P "$p")
    kill -KILL "$p" 2>/dev/null
    for k in $kids; do kill -KILL "$k" 2>/dev/null; done
  done
  wait 2>/dev/null
  ip netns del "$ns_a" 2>/dev/null
  ip netns del "$ns_b" 2>/dev/null
  [[ -n ${IAHRL_KEEP_TMP:-} ]] || rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  for f in "$work"/*.log; do [[ -f $f ]] && { echo "--- $f"; grep -v "route\]" "$f" | tail -25; }; done
  exit 1
}
# until_logged LOG PATTERN [COUNT [SECONDS]]: waits for COUNT lines of LOG matching PATTERN
# (grep -E) after line $from (set by `mark`: what a fault causes, not what came before it)
from=0
until_logged() {
  local log=$1 pattern=$2 count=${3:-1} seconds=${4:-120}
  for _ in $(seq $((seconds * 10))); do
    [[ $(tail -n +$((from + 1)) "$log" 2>/dev/null | grep -cE -- "$pattern") -ge $count ]] && return 0
    sleep 0.1
  done
  return 1
}
mark() { from=$(wc -l <"$1"); }
container_pid() {  # the pid of the launcher's child `iahrl container ... NAME`
  pgrep -P "$launcher" -f -- "container $bringup $1( |$)" | head -1
}
# the short settings: few warm-up transitions, frequent checkpoints and parameter messages
sets=(--set "decision.checkpoint=$work/d.ckpt" --set "decision.policy_file=$work/d.policy"
      --set decision.checkpoint_every=20 --set decision.publish_every=5
      --set decision.sac.warmup=16 --set decision.sac.batch=16)

# --- 1. faults ---------------------------------------------------------------------------
log=$work/faults.log
ROS_DOMAIN_ID=$domain ROS_LOCALHOST_ONLY=1 "$iahrl" launch "$bringup" \
  --set /decision.train_steps=60000 "${sets[@]}" >"$log" 2>&1 &
launcher=$!
pids+=("$launcher")
until_logged "$log" '\[learner\].* joined' 2 || fail "the two actors did not join the learner"
until_logged "$log" '\[learner\].*checkpoint .* at' 1 || fail "no checkpoint"
actor=$(container_pid actor_1)
[[ -n $actor ]] || fail "no actor_1 process"
mark "$log"
kill -KILL "$actor"
echo "killed actor_1 (pid $actor)"
until_logged "$log" "starting container 'actor_1' again" 1 30 || fail "actor_1 was not restarted"
until_logged "$log" '\[learner\].* joined' 1 60 || fail "the restarted actor did not join"
until_logged "$log" '\[actor_1\].*policy version [1-9][0-9]* from' 1 60 ||
  fail "the restarted actor did not take the learner's newest parameters"
echo "ok: actor_1 restarted and rejoined ($(grep -oE '\[actor_1\].*policy version [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+$'))"

mark "$log"
until_logged "$log" '\[learner\].*checkpoint .* at' 2 60 || fail "no checkpoint after the actor's restart"
learner=$(container_pid learner)
[[ -n $learner ]] || fail "no learner process"
mark "$log"
kill -KILL "$learner"
echo "killed the learner (pid $learner)"
until_logged "$log" "starting container 'learner' again" 1 30 || fail "the learner was not restarted"
until_logged "$log" '\[learner\].*loaded .*d\.ckpt \([1-9][0-9]* updates' 1 60 ||
  fail "the restarted learner did not resume from its checkpoint"
until_logged "$log" '\[learner\].* transitions lost \(' 1 60 ||
  fail "the restarted learner did not count the transitions it never had"
until_logged "$log" '\[actor_[01]\].*policy version [0-9]+ from .*\(a new learner\)' 2 60 ||
  fail "the actors did not take the restarted learner's parameters"
echo "ok: the learner restarted from its checkpoint; $(grep -oE 'transitions lost \([^)]*\)' "$log" | tail -1)"
for _ in $(seq 3000); do kill -0 "$launcher" 2>/dev/null || break; sleep 0.1; done
kill -0 "$launcher" 2>/dev/null && fail "the launch did not end within 300 s of the faults"
wait "$launcher"
rc=$?
[[ $rc -eq 0 ]] || fail "the launch exited $rc"
final=$(grep -oE 'trained for [0-9]+ steps \([^)]*\)' "$log" | tail -1)
[[ -n $final ]] || fail "the learner did not finish"
echo "ok: $final"

# --- 2. two hosts ------------------------------------------------------------------------
skip() { echo "SKIP (two hosts): $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "creating network namespaces needs root"
command -v ip >/dev/null || skip "no 'ip' command (Debian package iproute2)"
ip netns add "$ns_a" 2>"$work/netns.err" || skip "cannot create a network namespace: $(cat "$work/netns.err")"
ip netns add "$ns_b" || skip "cannot create a second network namespace"
ip link add "$veth_a" netns "$ns_a" type veth peer name "$veth_b" netns "$ns_b" || skip "cannot create a veth pair"
ip -n "$ns_a" addr add $addr_a/24 dev "$veth_a" || skip "cannot address the veth"
ip -n "$ns_b" addr add $addr_b/24 dev "$veth_b" || skip "cannot address the veth"
ip -n "$ns_a" link set lo up && ip -n "$ns_b" link set lo up || skip "cannot bring up lo"
ip -n "$ns_a" link set "$veth_a" up && ip -n "$ns_b" link set "$veth_b" up ||
  skip "cannot bring up the veth"
rm -f "$work"/d.ckpt*
host() {  # host NS PEER NAME: container NAME on host NS, its static peer PEER
  ip netns exec "$1" env -u ROS_LOCALHOST_ONLY ROS_DOMAIN_ID="$domain" \
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_STATIC_PEERS="$2" \
    "$iahrl" container "$bringup" "$3" --set /decision.train_steps=12000 "${sets[@]}" \
    >"$work/hosts_$3.log" 2>&1 &
  pids+=("$!")
}
# the actors first: the learner joins them later, as a restarted one would
host "$ns_b" $addr_a actor_0
host "$ns_b" $addr_a actor_1
sleep 2
host "$ns_a" $addr_b learner
learner=$!
for _ in $(seq 1200); do kill -0 "$learner" 2>/dev/null || break; sleep 0.1; done
kill -0 "$learner" 2>/dev/null && fail "the learner across the link did not finish in 120 s"
wait "$learner"
rc=$?
final=$(grep -oE 'trained for [0-9]+ steps \([^)]*\)' "$work/hosts_learner.log" | tail -1)
[[ $rc -eq 0 && $final == *"from 2 actors"* ]] || fail "two hosts: the learner exited $rc (${final:-not finished})"
updates=$(grep -oE '\(([0-9]+) updates' <<<"$final" | grep -oE '[0-9]+')
[[ ${updates:-0} -gt 0 ]] || fail "two hosts: no update ($final)"
for a in actor_0 actor_1; do
  grep -qE 'policy version [0-9]+ from' "$work/hosts_$a.log" ||
    fail "two hosts: $a took no policy from the learner"
done
echo "ok (two hosts): $final"
