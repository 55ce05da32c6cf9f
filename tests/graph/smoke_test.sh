#!/usr/bin/env bash
# Runs `iahrl launch GRAPH` and checks the exit code and output lines its "# expect-exit:" and
# "# expect-output:" comments name.   usage: smoke_test.sh IAHRL GRAPH
set -u
iahrl=$1 graph=$2
want_exit=$(sed -n 's/^# expect-exit: //p' "$graph")
out=$(timeout 60 "$iahrl" launch "$graph" 2>&1)
rc=$?
fail=0
if [[ "$rc" != "${want_exit:-0}" ]]; then
  echo "FAIL: exit code $rc, expected ${want_exit:-0}"; fail=1
fi
while IFS= read -r want; do
  grep -qF -- "$want" <<<"$out" || { echo "FAIL: output lacks: $want"; fail=1; }
done < <(sed -n 's/^# expect-output: //p' "$graph")
if [[ $fail -ne 0 ]]; then
  echo "---- output of iahrl launch $graph ----"; echo "$out" | tail -40
  exit 1
fi
echo "ok: $graph exited $rc as expected"
