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
    # The caller's own domain and discovery settings do not reach `iahrl graph` (the launches
    # get the experiment's domain; a value the bringup loader refuses must not end the call).
    from unittest import mock
    with mock.patch.dict(os.environ, ROS_DOMAIN_ID="240", ROS_LOCALHOST_ONLY="0"):
        try:
            q = ex.graph_params(iahrl, [train], path, "env")
            check("the caller's ROS_DOMAIN_ID=240 does not stop the parameters' resolution",
                  q.get("/sim", {}).get("task") == "three_way")
        except SystemExit as e:
            check("the caller's ROS_DOMAIN_ID=240 does not stop the parameters' resolution (%s)" % e, False)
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

# run() keeps an in-process evaluation's parameters in its record, reuses it while they hold and
# runs it again when one has changed (a default or a task's bringup): one always-go episode.
import contextlib
import io
import json
with tempfile.TemporaryDirectory() as tmp:
    os.symlink(os.path.join(os.path.abspath(build), "bin"), os.path.join(tmp, "bin"))
    a = argparse.Namespace(build=tmp, results=os.path.join(tmp, "results"), episodes=1, oracle_episodes=1,
                           steps=0, curve_every=0, shipped_seed0=False, set=[], variant="", force=False,
                           actors=0)
    os.environ.setdefault("SUMO_HOME", "/usr/share/sumo")

    def call():
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            record = ex.run(iahrl, "three_way", "always_0", 0, a)
        return record, err.getvalue()
    first, _ = call()
    kept = ex.load_json(ex.kept_path(a, "three_way_always_0_s0", 0))
    check("an in-process run keeps its parameters (%s)" % sorted(first.get("params", {})),
          first.get("params", {}).get("/predictor", {}).get("paths") == "signals" and
          kept is not None and kept.get("params") == first["params"])
    _, log = call()
    check("the same parameters: reused", "cached" in log)
    run_json = os.path.join(tmp, "experiments", "runs", "three_way_always_0_s0", "run.json")
    for path in (run_json, ex.kept_path(a, "three_way_always_0_s0", 0)):
        with open(path) as f:
            r = json.load(f)
        r["params"]["/predictor"]["paths"] = "lanes"  # as if the task's setup had changed since
        with open(path, "w") as f:
            json.dump(r, f)
    again, log = call()
    check("a changed parameter: run again, naming it (%s)" % log.strip()[-160:],
          "cached" not in log and "/predictor paths: 'lanes' -> 'signals'" in log and
          again["params"]["/predictor"]["paths"] == "signals")

# --seeds N --first-seed K: the seeds K..N-1 of a learning or random method, none of a
# deterministic one past seed 0 (two calls with disjoint seeds share the cores).
calls = {"": (None, 0), "--seeds 3": (3, 0), "--seeds 3 --first-seed 2": (3, 2)}
runs = {(c, m): list(ex.seeds_to_run(m, argparse.Namespace(seeds=n, first_seed=k)))
        for c, (n, k) in calls.items() for m in ("iahrl", "always_0")}
check("the seeds a call runs", runs == {("", "iahrl"): [0], ("", "always_0"): [0],
                                        ("--seeds 3", "iahrl"): [0, 1, 2], ("--seeds 3", "always_0"): [0],
                                        ("--seeds 3 --first-seed 2", "iahrl"): [2],
                                        ("--seeds 3 --first-seed 2", "always_0"): []})

# Which --set reaches which method: the learner's settings only the learners (also named by a
# fully qualified node name), the task's every method, the low level's all but SUMO's driver.
reach = {kv: sorted(m for m in ("iahrl", "always_0", "sumo") if ex.touches(m, kv))
         for kv in ("decision.sac.gamma=0.995", "/actor_0/decision.sac.gamma=0.995",
                    "sim.spawn_count=9", "/driving_1/sim.spawn_count=9", "predictor.paths=signals")}
check("the settings reach the methods they belong to (%s)" % reach,
      reach == {"decision.sac.gamma=0.995": ["iahrl"], "/actor_0/decision.sac.gamma=0.995": ["iahrl"],
                "sim.spawn_count=9": ["always_0", "iahrl", "sumo"],
                "/driving_1/sim.spawn_count=9": ["always_0", "iahrl", "sumo"],
                "predictor.paths=signals": ["always_0", "iahrl"]})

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

# Each experiment on the host takes a DDS domain no other holds (lock files in a folder of this
# test's own, so that no experiment running beside it is disturbed): with every domain but one
# held, another process gets that one; with none left it stops, naming the way out; a folder where
# no lock can be made stops it too; IAHRL_EXPERIMENT_DOMAIN names one, and holds it; the graphs it
# launches hold the lock while they run.
import fcntl
import subprocess
probe = ("import importlib.util, sys; spec = importlib.util.spec_from_file_location('e', sys.argv[1]); "
         "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m); print(m.experiment_domain())")
script = os.path.join(source, "tools", "experiment.py")
# takes a domain and leaves a launched child (a stand-in graph) holding its lock; prints both
keeper = ("import importlib.util, subprocess, sys; spec = importlib.util.spec_from_file_location('e', sys.argv[1]); "
          "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m); d = m.experiment_domain(); "
          "p = subprocess.Popen(['sleep', '30'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, "
          "pass_fds=m.children_keep_lock()); print(d, p.pid)")
with tempfile.TemporaryDirectory() as locks:
    env = {k: v for k, v in os.environ.items() if k != "IAHRL_EXPERIMENT_DOMAIN"}
    env["IAHRL_EXPERIMENT_LOCK_DIR"] = locks

    def domain_of(extra=None):
        return subprocess.run([sys.executable, "-c", probe, script], capture_output=True, text=True,
                              env=dict(env, **(extra or {})))
    held = []
    for d in list(ex.EXPERIMENT_DOMAINS)[:-1]:
        fd = os.open(os.path.join(locks, "iahrl-experiment-domain-%d.lock" % d), os.O_RDONLY | os.O_CREAT)
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.append(fd)
    out = domain_of()
    check("another experiment takes the one domain left (%s)" % (out.stdout.strip() or out.stderr.strip()[-200:]),
          out.returncode == 0 and out.stdout.strip() == str(ex.EXPERIMENT_DOMAINS[-1]))
    last = os.open(os.path.join(locks, "iahrl-experiment-domain-%d.lock" % ex.EXPERIMENT_DOMAINS[-1]), os.O_RDONLY)
    fcntl.flock(last, fcntl.LOCK_EX | fcntl.LOCK_NB)
    out = domain_of()
    check("with every domain held it stops, naming IAHRL_EXPERIMENT_DOMAIN",
          out.returncode != 0 and "IAHRL_EXPERIMENT_DOMAIN" in out.stderr and "held" in out.stderr)
    out = domain_of({"IAHRL_EXPERIMENT_DOMAIN": "142"})
    check("IAHRL_EXPERIMENT_DOMAIN names the domain", out.returncode == 0 and out.stdout.strip() == "142")
    out = domain_of({"IAHRL_EXPERIMENT_DOMAIN": "x"})
    check("a domain that is not a number is refused", out.returncode != 0 and "'x'" in out.stderr)
    os.close(last)
    # a pinned domain is locked too: with it pinned by a running experiment (its launched graph
    # holding it) and every other held, an automatic pick finds none left
    out = subprocess.run([sys.executable, "-c", keeper, script], capture_output=True, text=True,
                         env=dict(env, IAHRL_EXPERIMENT_DOMAIN=str(ex.EXPERIMENT_DOMAINS[-1])))
    pinned_child = int(out.stdout.split()[1])
    out = domain_of()
    check("a pinned domain is held against an automatic pick",
          out.returncode != 0 and "held" in out.stderr)
    os.kill(pinned_child, 9)
    for fd in held:
        os.close(fd)
    out = domain_of({"IAHRL_EXPERIMENT_LOCK_DIR": os.path.join(locks, "missing")})
    check("no lock can be made: it stops, naming IAHRL_EXPERIMENT_LOCK_DIR",
          out.returncode != 0 and "IAHRL_EXPERIMENT_LOCK_DIR" in out.stderr)
    # a launched graph keeps the domain while it runs, after its experiment has gone
    out = subprocess.run([sys.executable, "-c", keeper, script], capture_output=True, text=True, env=env)
    domain, child = (int(x) for x in out.stdout.split())
    fd = os.open(os.path.join(locks, "iahrl-experiment-domain-%d.lock" % domain), os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        check("a launched graph keeps its experiment's domain", False)
    except OSError:
        check("a launched graph keeps its experiment's domain", True)
    os.kill(child, 9)
    import time as _time
    for _ in range(50):  # the child is not ours to reap: wait for the kernel to drop its lock
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            freed = True
            break
        except OSError:
            freed = False
            _time.sleep(0.1)
    check("... and frees it when it ends", freed)
    os.close(fd)

finish()
