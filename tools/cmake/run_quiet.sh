#!/bin/sh
# Runs a code generator, showing its output only when it fails.
out=$("$@" 2>&1) || { status=$?; printf '%s\n' "$out" >&2; exit $status; }
