#!/usr/bin/env bash
# IAHRL_PROFILE_DIR: a container writes <name>.profile.csv with its span, its busy time and every
# component's callbacks, counted and timed; without the variable it writes nothing.
# usage: profile_test.sh IAHRL SOURCE_DIR
set -uo pipefail
iahrl=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

IAHRL_PROFILE_DIR=$work "$iahrl" launch "$src/bringup/talker_listener.yaml" \
  --set listener.expect=10 --set talker.rate_hz=100 >"$work/log" 2>&1 || fail "launch: $(tail -3 "$work/log")"
csv=$work/demo.profile.csv
[[ -f $csv ]] || fail "no $csv"
head -1 "$csv" | grep -qx "component,what,count,total_ns,max_ns" || fail "header: $(head -1 "$csv")"
grep -q "^demo,span,1," "$csv" || fail "no span line"
grep -q "^demo,busy,1," "$csv" || fail "no busy line"
talker=$(awk -F, '$1=="/talker" && $2=="callback timer" {print $3}' "$csv")
pings=$(awk -F, '$1=="/listener" && $2=="callback /ping" {print $3}' "$csv")
[[ ${talker:-0} -ge 10 ]] || fail "talker timer calls: '${talker:-}'"
[[ ${pings:-0} -ge 1 ]] || fail "listener /ping callbacks: '${pings:-}'"
awk -F, 'NR>1 && ($4 < 0 || $5 > $4) {bad=1} END {exit bad}' "$csv" || fail "negative or inconsistent times"

rm -f "$csv"
"$iahrl" launch "$src/bringup/talker_listener.yaml" --set listener.expect=3 >/dev/null 2>&1 ||
  fail "launch without profiling"
[[ ! -e $csv ]] || fail "a profile was written without IAHRL_PROFILE_DIR"
echo "profile: talker $talker timer calls, listener $pings /ping callbacks"
