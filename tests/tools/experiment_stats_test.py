#!/usr/bin/env python3
"""The statistics of tools/experiment.py against values worked out by hand: the Wilson interval,
the normal interval of a mean, per-episode means across seeds, and the paired sign-flip test."""
import importlib.util
import os
import sys

from checks import check, finish  # tests/tools/checks.py

spec = importlib.util.spec_from_file_location(
    "experiment", os.path.join(os.path.dirname(__file__), "..", "..", "tools", "experiment.py"))
ex = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ex)


lo, hi = ex.wilson(0, 200)
check("Wilson of 0/200 is [0, 0.0188]", lo == 0.0 and abs(hi - 0.01884) < 1e-4)
lo, hi = ex.wilson(100, 200)
check("Wilson of 100/200 is symmetric, [0.4314, 0.5686]", abs(lo - 0.43143) < 1e-4 and abs(hi - 0.56857) < 1e-4)
lo, hi = ex.wilson(190, 200)
check("Wilson of 190/200 is [0.9104, 0.9726]", abs(lo - 0.91042) < 1e-4 and abs(hi - 0.97262) < 1e-4)
lo, hi = ex.mean_ci([1.0, 2.0, 3.0, 4.0])
half = 1.959964 * (1.2909944 / 2.0)
check("normal interval of a mean", abs(lo - (2.5 - half)) < 1e-6 and abs(hi - (2.5 + half)) < 1e-6)
runs = [{"per_episode": [{"episode": 0, "success": True}, {"episode": 1, "success": False}]},
        {"per_episode": [{"episode": 0, "success": False}, {"episode": 1, "success": False}]}]
check("per-episode means across seeds", ex.per_episode(runs, "success") == {0: 0.5, 1: 0.0})
same = {i: float(i % 2) for i in range(100)}
diff, p, n = ex.paired_test(same, dict(same))
check("identical methods: difference 0, p 1", diff == 0 and p == 1.0 and n == 100)
better = {i: 1.0 for i in range(100)}
worse = {i: (1.0 if i < 60 else 0.0) for i in range(100)}
diff, p, n = ex.paired_test(better, worse)
check("40 of 100 episodes won, none lost: +0.40, p < 0.001", abs(diff - 0.4) < 1e-12 and p < 1e-3)
few = {i: (1.0 if i < 2 else 0.0) for i in range(100)}
diff, p, n = ex.paired_test(few, {i: 0.0 for i in range(100)})
check("2 of 100 won: p = 0.5 (exactly: 2 flips of 4 reach it)", abs(p - 0.5) < 0.02)
partial = {i: 1.0 for i in range(50)}
diff, p, n = ex.paired_test(partial, worse)
check("only common episodes are paired", n == 50 and diff == 0.0)

# Kept runs: a record written by one checkout is reported by the next without its build directory,
# and runs of two training budgets are kept side by side.
import argparse
import tempfile

with tempfile.TemporaryDirectory() as tmp:
    a = argparse.Namespace(build=os.path.join(tmp, "build"), results=os.path.join(tmp, "results"),
                           steps=600000, episodes=200, oracle_episodes=100, variant="", set=[],
                           seeds=None)
    base = {"task": "three_way", "seed": 0, "episodes": 200, "SR": 0.8, "CR": 0.2, "AR": 40.0,
            "AS": 170.0, "policy": ""}
    ex.keep(dict(base, method="iahrl", steps=600000, SR=0.83), a)
    ex.keep(dict(base, method="iahrl", steps=150000, SR=0.75), a)
    ex.keep(dict(base, method="always_0", steps=0), a)
    ex.keep(dict(base, method="oracle", steps=0, episodes=100), a)
    ex.keep(dict(base, method="oracle_frozen", steps=0, episodes=100), a)
    rows = ex.finished_runs(a, "three_way")
    check("kept runs are found without a build directory",
          sorted(rows) == ["always_0", "iahrl", "oracle", "oracle_frozen"])
    os.remove(os.path.join(a.results, "runs", "three_way_oracle_frozen_s0.json"))
    check("the run of the budget asked for", [r["SR"] for r in rows["iahrl"]] == [0.83])
    a.steps = 150000
    check("and the other budget's run beside it",
          [r["SR"] for r in ex.finished_runs(a, "three_way")["iahrl"]] == [0.75])
    ex.keep(dict(base, method="iahrl", steps=150000, seed=1, SR=0.7), a)
    check("every finished seed, by default",
          [r["SR"] for r in ex.finished_runs(a, "three_way")["iahrl"]] == [0.75, 0.7])
    a.seeds = 1
    check("--seeds N: seeds 0..N-1 only",
          [r["SR"] for r in ex.finished_runs(a, "three_way")["iahrl"]] == [0.75])
    a.seeds = None
    os.remove(os.path.join(a.results, "runs", "three_way_iahrl_s1_150000.json"))
    check("file names carry a learning run's budget",
          sorted(os.listdir(os.path.join(a.results, "runs"))) ==
          ["three_way_always_0_s0.json", "three_way_iahrl_s0_150000.json",
           "three_way_iahrl_s0_600000.json", "three_way_oracle_s0.json"])
    # A learner's variant names its learning runs; the evaluation-only methods, which it leaves as
    # they are, are the plain runs, unless the variant sets a sim.* (task) parameter.
    a.variant, a.set = "intra5", ["decision.sac.intra_option_stride=5"]
    ex.keep(dict(base, method="iahrl", steps=150000, SR=0.85, variant="intra5", sets=a.set), a)
    rows = ex.finished_runs(a, "three_way")
    check("a learner's variant: its own learning runs",
          [r["SR"] for r in rows["iahrl"]] == [0.85])
    check("a learner's variant: the plain baselines",
          sorted(rows) == ["always_0", "iahrl", "oracle"])
    check("a learner's variant sends no --set to a baseline",
          ex.graph_sets(a, "always_0") == [] and ex.rollout_sets(a, "oracle") == [] and
          ex.graph_sets(a, "iahrl") == ["--set", "decision.sac.intra_option_stride=5"])
    a.variant, a.set = "ignore1", ["sim.ignore_foe_prob=1"]
    check("a task variant: baselines of its own", ex.variant_of("always_0", a) == "ignore1" and
          "always_0" not in ex.finished_runs(a, "three_way"))
    a.variant, a.set = "sigma0.5", ["predictor.noise_sigma_m=0.5"]
    check("a predictor variant: baselines of its own", ex.variant_of("h_random", a) == "sigma0.5")
    a.variant, a.set = "mixed", ["predictor.noise_sigma_m=0.5", "decision.sac.intra_option_stride=5"]
    a.variant, a.set = "q500", ["sim.background.inflow_vph=500"]
    check("the bridge's background.* settings reach the rollout by its names",
          ex.rollout_sets(a, "always_0") == ["--set", "inflow_vph=500"] and
          ex.graph_sets(a, "h_random") == ["--set", "sim.background.inflow_vph=500"])
    a.variant, a.set = "sigcf", ["predictor.model=car_following", "imagination.fallback=longest_safe"]
    check("a low-level variant leaves SUMO's driver (no predictor, no imagination) the plain runs",
          ex.variant_of("sumo", a) == "" and ex.graph_sets(a, "sumo") == [] and
          ex.variant_of("always_0", a) == "sigcf")
    a.set = ["predictor.model=car_following", "sim.background.inflow_vph=500"]
    check("a task setting in it reaches SUMO's driver, alone",
          ex.variant_of("sumo", a) == "sigcf" and ex.graph_sets(a, "sumo") == ["--set", "sim.background.inflow_vph=500"])
    a.variant, a.set = "mixed", ["predictor.noise_sigma_m=0.5", "decision.sac.intra_option_stride=5"]
    check("a mixed variant: the learner's settings go to the learners only",
          ex.graph_sets(a, "h_random") == ["--set", "predictor.noise_sigma_m=0.5"] and
          ex.graph_sets(a, "hctrl") == ["--set", "predictor.noise_sigma_m=0.5", "--set",
                                        "decision.sac.intra_option_stride=5"])
    # --report --tables: the tables and figures go where it says, the shared runs stay where they are.
    import subprocess
    tables = os.path.join(tmp, "levers", "v")
    out = subprocess.run([sys.executable, os.path.join(os.path.dirname(ex.__file__), "experiment.py"),
                          "--task", "three_way", "--report", "--results", a.results, "--tables", tables,
                          "--build", a.build], capture_output=True, text=True)
    check("--tables: the report is written there (%s)" % out.stderr.strip()[-200:],
          out.returncode == 0 and os.path.exists(os.path.join(tables, "three_way.md")) and
          os.path.exists(os.path.join(tables, "three_way.csv")))
    check("--tables: nothing is written beside the runs",
          not os.path.exists(os.path.join(a.results, "three_way.md")))
finish()
