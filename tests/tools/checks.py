"""The tools tests' checks: each prints "ok: NAME" or "FAIL: NAME -- DETAIL", and finish() ends the
test with the failures named (exit status 1) or quietly (0)."""

import sys

failed = []


def check(name, ok, detail=""):
    print(("ok: " if ok else "FAIL: ") + name + ("" if ok or not detail else " -- " + str(detail)))
    if not ok:
        failed.append(name)
    return ok


def finish():
    if failed:
        sys.exit("%d failed: %s" % (len(failed), "; ".join(failed)))
    sys.exit(0)
