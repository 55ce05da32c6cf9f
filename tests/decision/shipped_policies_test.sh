#!/usr/bin/env bash
# Every shipped policy loads into its evaluation bringup and drives two episodes to the metrics.
# usage: shipped_policies_test.sh IAHRL SOURCE_DIR
set -u
iahrl=$1 src=$2
cd "$src" || exit 1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail=0 n=0
for policy in bringup/policies/*.policy; do
  [[ -e "$policy" ]] || continue
  name=$(basename "$policy" .policy)
  n=$((n + 1))
  log=$(timeout 120 "$iahrl" launch "bringup/$name.yaml" --set metrics.episodes=2 --set metrics.output_dir="$out" 2>&1)
  if grep -q "over 2 episodes" <<<"$log"; then
    echo "ok: $name"
  else
    echo "FAIL: $name"; echo "$log" | tail -15; fail=1
  fi
done
[[ $n -gt 0 ]] || { echo "FAIL: no shipped policies under bringup/policies"; exit 1; }
exit $fail
