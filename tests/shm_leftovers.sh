#!/usr/bin/env bash
# The suite's shared-memory check (a ctest fixture around every DDS test): `baseline` notes the
# Fast DDS files in /dev/shm that were already left behind before the suite; `check`, after the
# last test, fails if any file left behind by a process that is gone is not among them, and
# names each (`iahrl shm list`; graph/include/iahrl/graph/shm_files.hpp says what "left" is).
# Usage: shm_leftovers.sh baseline|check IAHRL BASELINE_FILE
set -euo pipefail
mode=$1 iahrl=$2 baseline=$3
leftovers() { "$iahrl" shm list --leftover 2>/dev/null | awk '{print $NF}' | sort; }
case $mode in
  baseline)
    leftovers > "$baseline"
    echo "$(wc -l < "$baseline") files already left behind before the suite" ;;
  check)
    [[ -f $baseline ]] || : > "$baseline"
    # Segments Fast DDS 2.9 abandoned half made (ShmFile::abandoned in shm_files.hpp: its bug, not
    # a leak of ours) are named and removed, not counted.
    while read -r state bytes _ _ _ name; do
      [[ $state == abandoned ]] || continue
      echo "note: an abandoned ${bytes}-byte segment $name (removed)"
      rm -f "/dev/shm/$name"
    done < <("$iahrl" shm list --leftover 2>/dev/null)
    new=$(comm -13 "$baseline" <(leftovers))
    if [[ -n $new ]]; then
      echo "FAIL: $(wc -l <<< "$new") shared-memory files left behind by the suite's processes:"
      "$iahrl" shm list --leftover 2>/dev/null | grep -F -f <(echo "$new")
      exit 1
    fi
    echo "ok: no shared-memory file left behind by the suite ($("$iahrl" shm list 2>&1 >/dev/null))" ;;
  *) echo "usage: $0 baseline|check IAHRL BASELINE_FILE" >&2; exit 2 ;;
esac
