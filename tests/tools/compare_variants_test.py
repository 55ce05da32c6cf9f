#!/usr/bin/env python3
"""tools/compare_variants.py on hand-made run records: the per-episode means over seeds, the
paired difference B - A over the episodes both sides ran, another method or training budget on
side B, and the error for a missing record."""
import json
import os
import subprocess
import sys
import tempfile
from checks import check, finish  # tests/tools/checks.py

tool = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "compare_variants.py")


def record(path, successes):
    eps = [{"episode": i, "return": 0.0, "steps": 10, "success": bool(s), "collision": not s}
           for i, s in enumerate(successes)]
    with open(path, "w") as f:
        json.dump({"SR": sum(successes) / len(successes), "per_episode": eps}, f)


def run(*args):
    p = subprocess.run([sys.executable, tool] + list(args), capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


with tempfile.TemporaryDirectory() as d:
    a, b = os.path.join(d, "a"), os.path.join(d, "b")
    os.makedirs(a)
    os.makedirs(b)
    # A, two seeds: episode means 1, 0.5, 0, 0 (SR 0.375); B, two seeds: 1, 1, 0.5, 0 (SR 0.625).
    record(os.path.join(a, "four_way_iahrl_x_s0_150000.json"), [1, 1, 0, 0])
    record(os.path.join(a, "four_way_iahrl_x_s1_150000.json"), [1, 0, 0, 0])
    record(os.path.join(b, "four_way_iahrl_y_s0_150000.json"), [1, 1, 1, 0])
    record(os.path.join(b, "four_way_iahrl_y_s1_150000.json"), [1, 1, 0, 0])
    rc, out = run("--task", "four_way", "--method", "iahrl", "--seeds", "2", "--a", a + ":x",
                  "--b", b + ":y")
    check("runs", rc == 0, out)
    check("A's SR and its seeds", "SR 0.375 ± 0.177 (0.500, 0.250)" in out, out)
    check("B's SR and its seeds", "SR 0.625 ± 0.177 (0.750, 0.500)" in out, out)
    # differences per episode 0, 0.5, 0.5, 0: mean +0.25; the sign flips that reach |1.0| are
    # those giving both 0.5s one sign: half of them, so p is about 0.5
    line = [x for x in out.splitlines() if x.startswith("B - A")]
    check("the paired difference over 4 episodes", line and "over 4 episodes: +0.250" in line[0], out)
    p = float(line[0].split("(p ")[1].rstrip(")")) if line else -1
    check("its p-value", 0.45 < p < 0.55, out)
    # an evaluation-only method's records carry no steps; the plain runs have no variant
    record(os.path.join(a, "four_way_always_0_s0.json"), [1, 0, 0, 0])
    record(os.path.join(b, "four_way_always_0_y_s0.json"), [1, 0, 0, 1])
    rc, out = run("--task", "four_way", "--method", "always_0", "--a", a + ":", "--b", b + ":y")
    check("an evaluation-only method, plain against a variant", rc == 0 and "+0.250" in out, out)
    # another method on side B: the frozen oracle against always-go, one variant
    record(os.path.join(b, "four_way_oracle_frozen_y_s0.json"), [1, 1, 1, 1])
    rc, out = run("--task", "four_way", "--method", "always_0", "--b-method", "oracle_frozen",
                  "--a", b + ":y", "--b", b + ":y")
    check("--b-method", rc == 0 and "over 4 episodes: +0.500" in out and "oracle_frozen" in out, out)
    # a longer training on side B: its records at --b-steps
    record(os.path.join(b, "four_way_iahrl_y_s0_600000.json"), [1, 1, 1, 1])
    rc, out = run("--task", "four_way", "--method", "iahrl", "--a", b + ":y", "--b", b + ":y", "--b-steps", "600000")
    check("--b-steps", rc == 0 and "over 4 episodes: +0.250" in out, out)
    rc, out = run("--task", "four_way", "--method", "iahrl", "--seeds", "3", "--a", a + ":x",
                  "--b", b + ":y")
    check("a missing seed is an error naming the record",
          rc != 0 and "four_way_iahrl_x_s2_150000.json: no such run record" in out, out)

finish()
