#!/usr/bin/env python3
"""tools/experiment.py's bookkeeping of runs: the record of a training graph's parameters
(graph_params, from `iahrl graph FILE --params`: every component's, the defaults as well as what
the bringup and --set give), the seeds a call runs, and when a kept run's parameters let a call
reuse it.

    experiment_params_test.py BUILD_DIR SOURCE_DIR
"""
import argparse
import importlib.util
import os
import sys
import tempfile
from checks import check, finish  # tests/tools/checks.py

build, source = sys.argv[1], sys.argv[2]
spec = importlib.util.spec_from_file_location("experiment", os.path.join(source, "tools", "experiment.py"))
ex = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ex)


iahrl = os.path.join(build, "bin", "iahrl")
train = os.path.join(source, "bringup", "train", "three_way_iahrl.yaml")
with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "params.yaml")
    p = ex.graph_params(iahrl, [train, "--set", "decision.sac.gamma=0.995", "--set", "predictor.paths=signals",
                                "--set", "decision.train_steps=1000"], path, "test")
    check("the parameter file is written", os.path.getsize(path) > 0)
    check("one entry per component", sorted(p) == ["/controller", "/decision", "/imagination", "/predictor",
                                                   "/route", "/sim"])
    d = p.get("/decision", {})
    check("an override", d.get("sac.gamma") == 0.995 and d.get("train_steps") == 1000)
    check("a default nobody sets, with its type", d.get("sac.batch") == 128 and isinstance(d.get("sac.batch"), int))
    check("a float default stays a float", isinstance(d.get("sac.tau"), float))
    check("a float written with an exponent stays a float (YAML 1.1)",
          isinstance(d.get("sac.lr"), float) and d.get("sac.lr") == 0.0003)
    check("the bringup's entry", d.get("policy") == "iahrl" and d.get("mode") == "train")
    check("another component's override", p.get("/predictor", {}).get("paths") == "signals")
    check("the task's", p.get("/sim", {}).get("task") == "three_way")
    # A graph that does not load ends the call with the reason, not with a record that lacks it.
    try:
        ex.graph_params(iahrl, [train, "--set", "decision.sac.nonsense=1"], path, "bad")
        check("an undeclared parameter ends the call", False)
    except SystemExit as e:
        check("an undeclared parameter ends the call, naming it", "nonsense" in str(e))

    # An evaluation-only method's record keeps its task's and low level's parameters (eval_params):
    # the junction tasks' bringups share bringup/params/junctions.yaml, the lane change keeps the
    # components' defaults, the in-process methods are the H-RANDOM graph's stack, and a variant's
    # settings reach them.
    plain = argparse.Namespace(set=[], variant="")
    go = ex.eval_params(iahrl, "three_way", "always_0", path, "go", plain)
    check("an evaluation-only run keeps the task's and the low level's nodes",
          sorted(go) == sorted(ex.EVAL_NODES))
    check("the junction setup", go["/predictor"].get("paths") == "signals" and
          go["/predictor"].get("model") == "car_following" and
          go["/imagination"].get("fallback") == "longest_safe" and
          go["/imagination"].get("collision_margin_growth_mps") == 0.2)
    lane = ex.eval_params(iahrl, "lane_change", "h_random", path, "lane", plain)
    check("the lane change keeps the defaults", lane["/predictor"].get("paths") == "lanes" and
          lane["/imagination"].get("fallback") == "stop" and lane["/sim"].get("task") == "lane_change")
    sumo = ex.eval_params(iahrl, "four_way", "sumo", path, "sumo", plain)
    check("SUMO's driver: its own graph", sumo["/sim"].get("ego_driver") == "sumo" and "/predictor" not in sumo)
    back = argparse.Namespace(set=["predictor.paths=lanes", "decision.sac.gamma=0.9"], variant="v")
    lanes = ex.eval_params(iahrl, "three_way", "oracle", path, "v", back)
    check("a variant's setting reaches an evaluation-only run (the learner's is not declared there)",
          lanes["/predictor"].get("paths") == "lanes")
    check("a changed task setup redoes an evaluation-only run",
          ex.param_changes(go, lanes) == ["/predictor paths: 'signals' -> 'lanes'"])

# --seeds N --first-seed K: the seeds K..N-1 of a learning or random method, none of a
# deterministic one past seed 0 (two calls with disjoint seeds share the cores).
calls = {"": (None, 0), "--seeds 3": (3, 0), "--seeds 3 --first-seed 2": (3, 2)}
runs = {(c, m): list(ex.seeds_to_run(m, argparse.Namespace(seeds=n, first_seed=k)))
        for c, (n, k) in calls.items() for m in ("iahrl", "always_0")}
check("the seeds a call runs", runs == {("", "iahrl"): [0], ("", "always_0"): [0],
                                        ("--seeds 3", "iahrl"): [0, 1, 2], ("--seeds 3", "always_0"): [0],
                                        ("--seeds 3 --first-seed 2", "iahrl"): [2],
                                        ("--seeds 3 --first-seed 2", "always_0"): []})

# A kept run is reused only if the parameters both graphs know have the same values; the run's
# own files (checkpoint, policy) and parameters added or dropped since do not count.
kept = {"/decision": {"sac.gamma": 0.99, "checkpoint": "build/a.ckpt", "old": 1}, "/sim": {"task": "three_way"}}
same = {"/decision": {"sac.gamma": 0.99, "checkpoint": "build-dev/a.ckpt", "new": 2}, "/sim": {"task": "three_way"},
        "/extra": {"x": 1}}
changed = {"/decision": {"sac.gamma": 0.995, "checkpoint": "build/a.ckpt"}, "/sim": {"task": "three_way"}}
check("the same parameters, other run files", ex.param_changes(kept, same) == [] and ex.same_params("r", kept, same))
check("a changed default is named", ex.param_changes(kept, changed) == ["/decision sac.gamma: 0.99 -> 0.995"] and
      not ex.same_params("r", kept, changed))
check("a record kept before the runs kept parameters matches on its settings", ex.same_params("r", None, changed))

# Each experiment.py on the host takes a DDS domain no other holds: with every domain but one held
# (this process's own among them), another process gets that one; with none left it stops, naming
# the way out.
import fcntl
import subprocess
held, free = [], None
for d in ex.EXPERIMENT_DOMAINS:
    f = open(os.path.join(tempfile.gettempdir(), "iahrl-experiment-domain-%d.lock" % d), "a")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.append(f)
    except OSError:
        f.close()  # this process's own, or another experiment's
probe = ("import importlib.util, sys; spec = importlib.util.spec_from_file_location('e', sys.argv[1]); "
         "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m); print(m.ENV['ROS_DOMAIN_ID'])")
env = {k: v for k, v in os.environ.items() if k != "IAHRL_EXPERIMENT_DOMAIN"}
script = os.path.join(source, "tools", "experiment.py")
if held:
    last = held.pop()
    free = int(os.path.basename(last.name).split("-")[-1].split(".")[0])
    last.close()
    out = subprocess.run([sys.executable, "-c", probe, script], capture_output=True, text=True, env=env)
    check("another experiment takes the one domain left (%s)" % (out.stdout.strip() or out.stderr.strip()[-200:]),
          out.returncode == 0 and out.stdout.strip() == str(free))
    held.append(open(last.name, "a"))
    fcntl.flock(held[-1], fcntl.LOCK_EX | fcntl.LOCK_NB)
out = subprocess.run([sys.executable, "-c", probe, script], capture_output=True, text=True, env=env)
check("with every domain held it stops, naming IAHRL_EXPERIMENT_DOMAIN",
      out.returncode != 0 and "IAHRL_EXPERIMENT_DOMAIN" in out.stderr)
out = subprocess.run([sys.executable, "-c", probe, script], capture_output=True, text=True,
                     env=dict(env, IAHRL_EXPERIMENT_DOMAIN="142"))
check("IAHRL_EXPERIMENT_DOMAIN names the domain", out.returncode == 0 and out.stdout.strip() == "142")
for f in held:
    f.close()

finish()
