#!/usr/bin/env python3
"""Trains and evaluates methods on tasks and writes the results table and plots.

    tools/experiment.py --task four_way --method iahrl [--seeds 3]
    tools/experiment.py --all [--seeds 3] [--steps 150000] [--episodes 200]

For a learning method (iahrl, hctrl) and each seed s: `iahrl launch bringup/train/<task>_<method>.yaml`
for --steps environment steps (training seeds s*100000...; checkpoint, policy file and logs under
build/experiments/), then the evaluation bringup on --episodes episodes (seeds 1000000..., disjoint
from training). Baselines are evaluated only: random and h_random once per seed (drawing with
decision.seed = s + 1, so seed 0 reproduces the evaluation bringup's seed 1), sumo
once (deterministic). A finished run is kept (build/experiments/runs/<task>_<method>_s<seed>/run.json)
and reused by later calls with the same settings, so seeds and methods can be added one call at a
time; --force redoes them, --report only rewrites the tables. Every finished run's record is also
kept under <results>/runs/ (<task>_<method>_s<seed>[_<steps>].json, committed with the tables),
so a later checkout reports it, and skips it, without the build directory; a learning run's
record also keeps every component's parameters in effect in its training graph (`params`, from
`iahrl graph FILE --params`), and a call trains such a run again when a parameter it shares with
the record now has another value (a changed default), saying which. A study (tools/study.py)
changes the graph with --set COMPONENT.PARAM=VALUE (every training and evaluation graph of the
call) under a --variant name of its own, which every run name and file of the call carries
(<task>_<method>_<variant>_s<seed>), so the variants of a sweep never share a checkpoint. --actors N
trains with N actor containers and one learner (the variant actors<N>; bringup/train/*_distributed.yaml). Each call rewrites (in --tables, default --results) results/<task>.csv (method, AR, AS, SR, CR as fractions,
their standard deviation over seeds, the seed count), results/<task>_runs.csv (one row per run)
and results/<task>.md from every finished run
of the task, plus results/<task>_learning.png (training returns) and results/summary.png (success
and collision rates per task) (matplotlib, installed by tools/quickstart.sh). Run from
the repository root; a killed training resumes from its checkpoint. Each call runs its graphs on one DDS domain of
its own (one of 100-149 no other experiment on the host holds, or IAHRL_EXPERIMENT_DOMAIN; README,
"DDS domains"), discovery on this host only.
"""
import argparse
import csv
import json
import os
import re
import statistics
import subprocess
import random
import sys
import time

TASKS = ["three_way", "four_way", "five_way", "roundabout", "lane_change"]
METHODS = ["random", "h_random", "always_0", "always_1", "always_2", "sumo", "hctrl", "iahrl", "oracle",
           "oracle_frozen"]
LEARNING = {"iahrl", "hctrl"}
# Scripted and privileged high levels on the in-process stack (build/bin/iahrl_rollout, which
# drives exactly the graph's episodes; tests/rollout): deterministic, one run each.
# The privileged high levels: oracle re-simulates every behaviour with the episode's own future;
# oracle_frozen with the future frozen at each decision (iahrl_rollout --future frozen: no later
# insertions, no speed noise), what the current state alone predicts.
ORACLES = {"oracle", "oracle_frozen"}
ROLLOUT = {"always_0", "always_1", "always_2"} | ORACLES
DETERMINISTIC = ROLLOUT | {"sumo"}
ACTIONS = {"lane_change": 3}  # behaviours per task (2 elsewhere)


def methods_of(task):
    """The methods that exist for a task: always_k for each of its behaviours."""
    n = ACTIONS.get(task, 2)
    return [m for m in METHODS if not m.startswith("always_") or int(m[7:]) < n]
EPISODE = re.compile(r"episode (\d+) \(seed \d+\): (\w+) after (\d+) steps, return (-?[\d.e+-]+)")


# Every launch of this process on its own DDS domain, discovery on this host only: a graph started
# beside an experiment on the same domain would otherwise mix its /sim/step and /control/command
# into the run (seen: "the end of episode 0 was missed", and runs trained or evaluated with
# another graph's steps when the domain was drawn from the process id). The domain is one of
# 100-149 that no other experiment on this host holds: a lock file per domain under
# IAHRL_EXPERIMENT_LOCK_DIR (default /tmp), taken at the first launch and held until this process
# and the graphs it started have all ended (the launches inherit it). IAHRL_EXPERIMENT_DOMAIN names
# a domain instead (no lock).
EXPERIMENT_DOMAINS = range(100, 150)
_domain = None
_domain_fd = None


def _lock_domain(lock_dir, domain):
    """The fd of `domain`'s lock file in `lock_dir`, locked; None when another experiment holds
    it, -1 when no lock file can be opened there."""
    import fcntl
    path = os.path.join(lock_dir, "iahrl-experiment-domain-%d.lock" % domain)
    fd = None
    for flags in (os.O_RDONLY | os.O_CREAT, os.O_RDONLY):  # read-only: flock needs no write
        try:                                               # access, so another user's file serves
            fd = os.open(path, flags, 0o666)
            break
        except OSError:
            pass
    if fd is None:
        return -1
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    os.set_inheritable(fd, True)  # the graphs launched keep it while they run
    return fd


def experiment_domain():
    """This process's DDS domain (above), chosen once."""
    global _domain, _domain_fd
    if _domain is not None:
        return _domain
    lock_dir = os.environ.get("IAHRL_EXPERIMENT_LOCK_DIR", "/tmp")
    pinned = os.environ.get("IAHRL_EXPERIMENT_DOMAIN")
    if pinned:
        if not pinned.isdigit():
            sys.exit("IAHRL_EXPERIMENT_DOMAIN must be a DDS domain id, not %r" % pinned)
        # Locked when the lock folder allows it, so that no automatic pick lands on it; a
        # pinned domain another experiment holds is still taken: pinning is the user's choice.
        fd = _lock_domain(lock_dir, int(pinned))
        _domain, _domain_fd = int(pinned), (fd if fd is not None and fd >= 0 else None)
        return _domain
    n, unusable = len(EXPERIMENT_DOMAINS), 0
    for i in range(n):
        domain = EXPERIMENT_DOMAINS[(os.getpid() + i) % n]
        fd = _lock_domain(lock_dir, domain)
        if fd == -1:
            unusable += 1
        elif fd is not None:
            _domain, _domain_fd = domain, fd
            return _domain
    if unusable == n:
        sys.exit("no lock file can be made in %s (IAHRL_EXPERIMENT_LOCK_DIR) to take a DDS domain; set "
                 "IAHRL_EXPERIMENT_DOMAIN to one no other experiment uses" % lock_dir)
    sys.exit("every experiment domain (%d-%d) is held by another experiment on this host; set "
             "IAHRL_EXPERIMENT_DOMAIN" % (EXPERIMENT_DOMAINS[0], EXPERIMENT_DOMAINS[-1]))


def launch_env():
    """The environment of every graph this process launches: its domain, this host only."""
    return dict(os.environ, ROS_DOMAIN_ID=str(experiment_domain()), ROS_LOCALHOST_ONLY="1")


def children_keep_lock():
    """Popen's pass_fds for a launch: the domain's lock stays held while the graph runs."""
    return (_domain_fd,) if _domain_fd is not None else ()


def bar(label, done, total, width=30):
    filled = int(width * min(done, total) / max(total, 1))
    sys.stderr.write("\r%-32s [%s%s] %d/%d" % (label, "#" * filled, "." * (width - filled), min(done, total), total))
    sys.stderr.flush()


def launch(args, label, total, unit, log_path, on_episode):
    """Runs `iahrl launch`, showing progress in episodes or steps; returns the exit code."""
    done = 0
    with open(log_path, "w") as log:
        env = launch_env()  # takes the domain (and its lock) before the lock is passed on
        proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                env=env, pass_fds=children_keep_lock())
        for line in proc.stdout:
            log.write(line)
            m = EPISODE.search(line)
            if m:
                steps = int(m.group(3))
                on_episode(steps, float(m.group(4)))
                done += steps if unit == "steps" else 1
                bar(label, done, total)
        rc = proc.wait()
    sys.stderr.write("\n")
    return rc


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def episodes_of(method, a):
    """Evaluation episodes of a method's run: the oracles re-simulate every decision and run the
    first --oracle-episodes of the others' episodes."""
    return a.oracle_episodes if method in ORACLES else a.episodes


def run_name(task, method, seed, variant=""):
    return "%s_%s%s_s%d" % (task, method, "_" + variant if variant else "", seed)


def touches(method, kv):
    """Whether a --set COMPONENT.PARAM=VALUE reaches a method's episodes: the learner's own
    (decision.*) only the learning methods'; SUMO's driver (its graph: the bridge and the metrics)
    only the task's (sim.*); anything else every method whose stack has the component."""
    # the component's name, also of a fully qualified one ("/actor_0/decision.sac.gamma=...")
    component = kv.split("=", 1)[0].split(".", 1)[0].rsplit("/", 1)[-1]
    if component == "decision":
        return method in LEARNING
    return method != "sumo" or component in ("sim", "metrics")


def variant_of(method, a):
    """The variant a method's runs are named and kept under. A variant none of whose settings
    reach an evaluation-only method (touches: the learner's settings, decision.*, or none at all,
    as for distributed actors; for SUMO's driver anything but the task) leaves it as it is: it
    shares the plain runs. Any other setting (the task, the predictor, the planner, the
    controller) makes its runs the variant's too."""
    if method in LEARNING or any(touches(method, kv) for kv in a.set):
        return a.variant
    return ""


def graph_sets(a, method):
    """The call's --set overrides as `iahrl launch` arguments (none for a method they leave as it
    is: variant_of; --set needs --variant): those that reach the method's graph (touches; the
    random and SUMO graphs' decision components declare none of the learner's parameters, SUMO's
    graph has no predictor or imagination)."""
    if not variant_of(method, a):
        return []
    return [x for kv in a.set if touches(method, kv) for x in ("--set", kv)]


def run(iahrl, task, method, seed, a):
    """Trains (learning methods) and evaluates one (task, method, seed); reuses a finished run whose
    settings match. Returns the run's record (settings and metrics)."""
    variant = variant_of(method, a)
    name = run_name(task, method, seed, variant)
    exp = os.path.join(a.build, "experiments")
    out = os.path.join(exp, "runs", name)
    os.makedirs(out, exist_ok=True)
    shipped = a.shipped_seed0 and seed == 0 and method in LEARNING
    episodes = episodes_of(method, a)
    want = {"task": task, "method": method, "seed": seed, "episodes": episodes,
            "curve_every": a.curve_every if method in LEARNING and not shipped else 0,
            "steps": a.steps if method in LEARNING and not shipped else 0,
            "policy": ("bringup/policies/%s_%s.policy" % (task, method) if shipped else
                       os.path.join(exp, name + ".policy") if method in LEARNING else ""),
            # the random policies' draws: seed s + 1, so seed 0 is the evaluation bringup's own seed 1
            "decision_seed": seed + 1 if method in ("random", "h_random") else seed}
    if variant:  # only then, so records kept before the keys existed still match
        want.update(variant=variant, sets=list(a.set))
    if a.actors and method in LEARNING and not shipped:
        want.update(actors=a.actors)
    record = load_json(os.path.join(out, "run.json"))
    kept = load_json(kept_path(a, name, want["steps"]))
    if kept and not (record and all(record.get(k) == v for k, v in want.items())):
        record = kept  # finished in an earlier checkout: results/.../runs keeps every record
    if record and method in LEARNING:
        record.setdefault("decision_seed", record.get("seed"))  # runs kept before the key existed
    train = training_args(task, method, seed, name, exp, a) if method in LEARNING and not shipped else None
    # The parameter file (a training graph's, or an evaluation-only run's eval_params) replaces the
    # run's own only when the run is done again (another budget of the same name may be training
    # in this folder now).
    params_file = os.path.join(out, "params.yaml.%d" % os.getpid())
    params = graph_params(iahrl, train, params_file, name) if train else \
        None if method in LEARNING else eval_params(iahrl, task, method, params_file, name, a)
    if not a.force and record and all(record.get(k) == v for k, v in want.items()) and \
            same_params(name, record.get("params"), params):
        if os.path.exists(params_file):
            os.remove(params_file)
        sys.stderr.write("%-32s cached (%s)\n" % (name, os.path.join(out, "run.json")))
        return record
    in_process = rollout_sets(a, method) if method in ROLLOUT else []  # refused --set end the call here
    if os.path.exists(params_file):
        os.replace(params_file, os.path.join(out, "params.yaml"))
    sets = []
    t0 = time.time()
    if method in ROLLOUT:
        policy = "oracle" if method in ORACLES else "fixed:" + method[7:]
        future = ["--future", "frozen"] if method == "oracle_frozen" else []
        rollout = os.path.join(a.build, "bin", "iahrl_rollout")
        rc = launch([rollout, "--task", task, "--policy", policy, "--episodes", str(episodes), "--seed", "1000000",
                     "--method", method, "--out", out, "--stem", "result"] + future + in_process,
                    "eval  " + name, episodes, "episodes", os.path.join(out, "eval.log"), lambda s, r: None)
        if rc != 0:
            sys.exit("evaluating %s failed (exit %d): see %s" % (name, rc, os.path.join(out, "eval.log")))
        record = finish(out, want, t0, a)
        record["params"] = params
        save(out, record, a)
        return record
    if train:
        policy = os.path.join(exp, name + ".policy")
        rc = launch([iahrl, "launch"] + train,
                    "train " + name, a.steps, "steps", os.path.join(out, "train.log"), lambda s, r: None)
        if rc != 0:
            sys.exit("training %s failed (exit %d): see %s" % (name, rc, os.path.join(out, "train.log")))
        curve = greedy_curve(iahrl, task, method, name, policy, out, a)
        sets = ["--set", "decision.checkpoint=" + policy]
        want["policy"] = policy
    elif method in ("random", "h_random"):
        sets = ["--set", "decision.seed=%d" % want["decision_seed"]]
    rc = launch([iahrl, "launch", "bringup/%s_%s.yaml" % (task, method), "--set", "metrics.episodes=%d" % a.episodes,
                 "--set", "metrics.output_dir=" + out, "--set", "metrics.file_stem=result"] + sets + graph_sets(a, method),
                "eval  " + name, a.episodes, "episodes", os.path.join(out, "eval.log"), lambda s, r: None)
    if rc != 0:
        sys.exit("evaluating %s failed (exit %d): see %s" % (name, rc, os.path.join(out, "eval.log")))
    record = finish(out, want, t0, a)
    if method in LEARNING and not shipped:
        record["curve"] = curve
    if params is not None:
        record["params"] = params
        save(out, record, a)
    return record


def training_args(task, method, seed, name, exp, a):
    """`iahrl launch` arguments that train one seed of a learning method."""
    # The checkpoint carries the budget: a training resumes from its own (a killed run), never from
    # a finished run of another budget under the same name (which would end a shorter one at once).
    ckpt = os.path.join(exp, "%s_%d.ckpt" % (name, a.steps))
    policy = os.path.join(exp, name + ".policy")
    if a.actors:
        # N actor containers and one learner (bringup/train/<task>_<method>_distributed.yaml):
        # actor i drives the seeds s*100000 + i, + N, ... and samples with decision seed s + i;
        # the learner (replica 0 of 1) has decision seed s and counts the steps of all.
        train = ["bringup/train/%s_%s_distributed.yaml" % (task, method), "--set", "actor.replicas=%d" % a.actors,
                 "--set", "decision.seed=$(replica + %d)" % seed,
                 "--set", "sim.seed=$(replica + %d)" % (seed * 100000),
                 "--set", "/decision.train_steps=%d" % a.steps]
    else:
        train = ["bringup/train/%s_%s.yaml" % (task, method), "--set", "decision.seed=%d" % seed,
                 "--set", "sim.seed=%d" % (seed * 100000), "--set", "decision.train_steps=%d" % a.steps]
    return train + ["--set", "decision.checkpoint=" + ckpt, "--set", "decision.policy_file=" + policy,
                    "--set", "decision.snapshot_every=%d" % a.curve_every] + graph_sets(a, method)


# Parameters that name a run's own files (under the build directory it ran in): not settings.
RUN_FILES = {"checkpoint", "policy_file", "output_dir"}


def param_changes(kept, now):
    """The parameters whose value in effect differs between a kept run's training graph and this
    call's, as "node name: kept -> now". Only parameters both know count (one added since, or
    dropped, has no kept value to compare) and not the run's own files (RUN_FILES)."""
    out = []
    for node in sorted(set(kept) & set(now)):
        for key in sorted(set(kept[node]) & set(now[node])):
            if key.split(".")[-1] not in RUN_FILES and kept[node][key] != now[node][key]:
                out.append("%s %s: %r -> %r" % (node, key, kept[node][key], now[node][key]))
    return out


def same_params(name, kept, now):
    """Whether a finished run ran with the parameters this call would run it with (a learning
    run's training graph, an evaluation-only run's eval_params; records kept before the runs kept
    their parameters match on their settings alone); a mismatch (a default changed since) is
    reported and the run redone."""
    if kept is None or now is None:
        return True
    changes = param_changes(kept, now)
    if changes:
        sys.stderr.write("%s: its record ran with other parameters than this call's (a default "
                         "changed since?), so it is run again: %s\n" % (name, "; ".join(changes)))
    return not changes


SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # the repository: tools/..

# The nodes whose parameters make an evaluation-only method's episodes: the task and the low level
# (the decision's are the method itself, the metrics' only count and write).
EVAL_NODES = {"/sim", "/route", "/predictor", "/imagination", "/controller"}


def eval_params(iahrl, task, method, path, name, a):
    """The parameters in effect for an evaluation-only method's episodes (EVAL_NODES of its graph,
    graph_params), kept in its record so that a default changed later (a task's bringups, a
    component's) redoes the run instead of reusing it. The in-process methods (always-k, the
    oracles) are the H-RANDOM graph's stack (iahrl_rollout's reference_config; tests/rollout)."""
    graph = os.path.join(SOURCE, "bringup", "%s_%s.yaml" % (task, "h_random" if method in ROLLOUT else method))
    params = graph_params(iahrl, [graph] + graph_sets(a, "h_random" if method in ROLLOUT else method), path, name)
    return {node: v for node, v in params.items() if node in EVAL_NODES}


def graph_params(iahrl, launch_args, path, name):
    """Every component's parameters in effect in a training graph (`iahrl graph FILE --params`:
    the components' defaults, the bringup's files and entries, every --set), as {node: {dotted
    name: value}}, and in `path` as a ROS 2 parameter file. A run's record keeps them, so that what
    a run trained with stays known when a default changes later."""
    import yaml  # python3-yaml (tools/deps/debian-packages.txt)
    # `iahrl graph` starts no DDS participant: no domain lock is needed, only a valid domain and
    # discovery setting, as the launches get (the user's own values could be refused there)
    proc = subprocess.run([iahrl, "graph", launch_args[0], "--params", path] + launch_args[1:],
                          capture_output=True, text=True,
                          env=dict(os.environ, ROS_DOMAIN_ID="0", ROS_LOCALHOST_ONLY="1"))
    if proc.returncode != 0:
        sys.exit("resolving the parameters of %s failed (exit %d): %s" % (name, proc.returncode, proc.stderr.strip()))
    with open(path) as f:
        doc = yaml.safe_load(f) or {}
    out = {}
    for node, entry in doc.items():
        flat = {}

        def walk(prefix, m):
            for k, v in m.items():  # str(): a name such as `on` or `1` is a YAML 1.1 bool or int
                if isinstance(v, dict):
                    walk(prefix + str(k) + ".", v)
                else:
                    flat[prefix + str(k)] = v
        walk("", (entry or {}).get("ros__parameters") or {})
        out[node] = flat
    return out


def greedy_curve(iahrl, task, method, name, policy, out, a):
    """The learning curve: every snapshot of the training (decision.snapshot_every) evaluated
    greedily on the --curve-episodes calibration episodes (seeds 7000000..., disjoint from training
    and from the evaluation). [(steps, SR, CR, AR, AS)], the untrained policy first."""
    if a.curve_every <= 0:
        return []
    curve = []
    stem = policy[:-len(".policy")]
    for steps in range(0, a.steps + 1, a.curve_every):
        snap = "%s_step%d.policy" % (stem, steps)
        if not os.path.exists(snap):
            continue
        cdir = os.path.join(out, "curve")
        rc = launch([iahrl, "launch", "bringup/%s_%s.yaml" % (task, method), "--set", "decision.checkpoint=" + snap,
                     "--set", "sim.seed=7000000", "--set", "metrics.episodes=%d" % a.curve_episodes,
                     "--set", "metrics.output_dir=" + cdir, "--set", "metrics.file_stem=step%d" % steps] +
                    graph_sets(a, method),
                    "curve %s@%d" % (name, steps), a.curve_episodes, "episodes",
                    os.path.join(cdir + ".log"), lambda s, r: None)
        r = load_json(os.path.join(cdir, "step%d.json" % steps))
        if rc != 0 or r is None:
            sys.exit("evaluating the snapshot %s failed (exit %d): see %s.log" % (snap, rc, cdir))
        curve.append([steps, r["SR"], r["CR"], r["AR"], r["AS"]])
    return curve


def finish(out, want, t0, a):
    """The run's record from its result.json: the metrics, every episode, the wall time."""
    result = load_json(os.path.join(out, "result.json"))
    if result is None:
        sys.exit("evaluating %s wrote no %s" % (out, os.path.join(out, "result.json")))
    record = dict(want, **{k: result[k] for k in ("AR", "AS", "SR", "CR")})
    record["per_episode"] = [{k: e[k] for k in ("episode", "return", "steps", "success", "collision")}
                             for e in result.get("per_episode", [])]
    record["wall_s"] = round(time.time() - t0, 1)
    sys.stderr.write("%-32s %.0f s\n" % (os.path.basename(out), record["wall_s"]))
    save(out, record, a)
    return record


def kept_path(a, name, steps):
    """The committed copy of a run's record: <results>/runs/<name>[_<steps>].json (a learning
    run's training budget in the name, so runs of two budgets are both kept)."""
    return os.path.join(a.results, "runs", "%s%s.json" % (name, "_%d" % steps if steps else ""))


def save(out, record, a):
    """Writes the run's record to its run directory and keeps a copy under <results>/runs."""
    with open(os.path.join(out, "run.json"), "w") as f:
        json.dump(record, f, indent=1)
    keep(record, a)


def keep(record, a):
    """The copy under <results>/runs (committed with the tables): a later checkout reports and
    reuses the run without its build directory."""
    kept = kept_path(a, record_name(record), record["steps"])
    if load_json(kept) == record:
        return
    os.makedirs(os.path.dirname(kept), exist_ok=True)
    with open(kept, "w") as f:
        json.dump(record, f, indent=0, separators=(",", ":"))
        f.write("\n")


def record_name(record):
    return run_name(record["task"], record["method"], record["seed"], record.get("variant", ""))


# The predictor's and the imagination's parameters iahrl_rollout takes, by their names there.
ROLLOUT_KEYS = {
    "predictor.paths": "paths",
    "predictor.model": "model",
    "predictor.accel_mps2": "follow_accel_mps2",
    "predictor.decel_mps2": "follow_decel_mps2",
    "predictor.headway_s": "follow_headway_s",
    "predictor.min_gap_m": "follow_min_gap_m",
    "imagination.collision_margin_m": "collision_margin_m",
    "imagination.collision_margin_growth_mps": "collision_margin_growth_mps",
    "imagination.fallback": "fallback",
    # the bridge's background.* parameters, which the rollout names without the group
    "sim.background.inflow_vph": "inflow_vph",
    "sim.background.ignore_foe_prob": "ignore_foe_prob",
    "sim.background.sigma": "sigma",
    "sim.background.impatience": "impatience",
}


def rollout_sets(a, method):
    """The --set overrides iahrl_rollout takes (the task's sim parameters, without the component
    prefix); any other component's parameter has no in-process counterpart there."""
    out = []
    if not variant_of(method, a):
        return out
    for kv in a.set:
        key, _, value = kv.partition("=")
        if key.startswith("decision."):  # the learner's: no scripted method or oracle has one
            continue
        if key in ROLLOUT_KEYS:
            out += ["--set", ROLLOUT_KEYS[key] + "=" + value]
            continue
        if not key.startswith("sim."):
            sys.exit("--set %s: the scripted and oracle methods run in process (iahrl_rollout), which "
                     "takes sim.* task parameters and %s only"
                     % (kv, ", ".join(sorted(ROLLOUT_KEYS))))
        out += ["--set", key[len("sim."):] + "=" + value]
    return out


def seeds_to_run(method, a):
    """The seeds a call trains and evaluates: --first-seed..--seeds-1 (seed 0 only by default); a
    deterministic method has seed 0 alone, so a call from a later first seed runs none of it."""
    return range(a.first_seed, 1 if method in DETERMINISTIC else a.seeds or 1)


def finished_runs(a, task):
    """Every finished run of the task with the current settings, by method: under
    build/experiments/runs, else the copy kept under <results>/runs; with --seeds N, seeds 0..N-1
    only (a variant trained with more seeds elsewhere does not change this call's tables)."""
    rows = {}
    root = os.path.join(a.build, "experiments", "runs")
    for method in methods_of(task):
        for seed in range(a.seeds or 1000):
            name = run_name(task, method, seed, variant_of(method, a))
            episodes = episodes_of(method, a)

            def fits(record, steps):
                return record is not None and record.get("episodes") == episodes and \
                    (method not in LEARNING or record.get("steps") == steps)
            # this build's run, else the kept copy; a trained run of the budget before the
            # shipped policy's (steps 0)
            candidates = [(load_json(os.path.join(root, name, "run.json")), a.steps if method in LEARNING else 0),
                          (load_json(kept_path(a, name, a.steps if method in LEARNING else 0)), a.steps if method in LEARNING else 0)]
            if method in LEARNING:
                candidates += [(load_json(os.path.join(root, name, "run.json")), 0), (load_json(kept_path(a, name, 0)), 0)]
            record = next((r for r, steps in candidates if fits(r, steps)), None)
            if record is not None:
                rows.setdefault(method, []).append(record)
    return rows


def learning_curves(a, task, rows):
    """Greedy evaluation curves (run.json "curve") where runs have them, else the training returns."""
    greedy = {"%s seed %d" % (m, r["seed"]): r["curve"] for m, rs in rows.items() for r in rs if r.get("curve")}
    if greedy:
        return {"greedy": greedy, "baselines": {m: statistics.mean(r["SR"] for r in rs)
                                                for m, rs in rows.items() if m not in LEARNING}}
    curves = {}
    for method, records in rows.items():
        for r in records:
            log = os.path.join(a.build, "experiments", "runs", run_name(task, method, r["seed"], a.variant), "train.log")
            if method not in LEARNING or not os.path.exists(log):
                continue
            total, curve = 0, []
            with open(log) as f:
                for line in f:
                    m = EPISODE.search(line)
                    if m:
                        total += int(m.group(3))
                        curve.append((total, float(m.group(4)), m.group(2) == "success"))
            curves["%s seed %d" % (method, r["seed"])] = curve
    return curves


def spread(values):
    return statistics.stdev(values) if len(values) > 1 else 0.0


def wilson(successes, n, z=1.959964):
    """95% Wilson score interval of a proportion."""
    if n == 0:
        return (0.0, 0.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * ((p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def mean_ci(values, z=1.959964):
    if len(values) < 2:
        return (values[0], values[0]) if values else (0.0, 0.0)
    m, half = statistics.mean(values), z * statistics.stdev(values) / len(values) ** 0.5
    return (m - half, m + half)


def per_episode(runs, key):
    """episode index -> the mean of `key` over the method's runs (seeds) on that episode."""
    by = {}
    for r in runs:
        for e in r.get("per_episode", []):
            by.setdefault(e["episode"], []).append(float(e[key]))
    return {i: statistics.mean(v) for i, v in by.items()}


def paired_test(a, b, rounds=20000):
    """Two-sided sign-flip permutation test of mean(a_i - b_i) over the episodes both have:
    (mean difference, p-value, episodes)."""
    common = sorted(set(a) & set(b))
    d = [a[i] - b[i] for i in common]
    if not d:
        return (0.0, 1.0, 0)
    observed = abs(sum(d))
    rng = random.Random(12345)
    hits = sum(1 for _ in range(rounds) if abs(sum(x if rng.random() < 0.5 else -x for x in d)) >= observed - 1e-12)
    return (sum(d) / len(d), (hits + 1) / (rounds + 1), len(d))


def method_stats(runs, iahrl_sr):
    """Means, 95% intervals and IAHRL's paired difference for one method's runs."""
    m = {k: statistics.mean([r[k] for r in runs]) for k in ("AR", "AS", "SR", "CR")}
    st = dict(m, seeds=len(runs), SR_std=spread([r["SR"] for r in runs]), CR_std=spread([r["CR"] for r in runs]),
              AR_std=spread([r["AR"] for r in runs]), AS_std=spread([r["AS"] for r in runs]))
    eps = [e for r in runs for e in r.get("per_episode", [])]
    st["episodes"] = len(eps) // max(1, len(runs))
    if eps and len(runs) > 1:  # the seeds share their episodes: intervals over episode means
        st["SR_lo"], st["SR_hi"] = mean_ci(list(per_episode(runs, "success").values()))
        st["CR_lo"], st["CR_hi"] = mean_ci(list(per_episode(runs, "collision").values()))
        st["AS_lo"], st["AS_hi"] = mean_ci(list(per_episode(runs, "steps").values()))
    elif eps:
        st["SR_lo"], st["SR_hi"] = wilson(sum(1 for e in eps if e["success"]), len(eps))
        st["CR_lo"], st["CR_hi"] = wilson(sum(1 for e in eps if e["collision"]), len(eps))
        st["AS_lo"], st["AS_hi"] = mean_ci([float(e["steps"]) for e in eps])
    st["paired_dSR"], st["paired_p"] = None, None
    if iahrl_sr is not None and eps:
        diff, pv, k = paired_test(iahrl_sr, per_episode(runs, "success"))
        if k:  # rounded off float noise, so an exact half rounds alike here and from the CSV
            st["paired_dSR"], st["paired_p"] = round(diff, 10), pv
    return st


def write_task(results_dir, task, rows, curves):
    os.makedirs(results_dir, exist_ok=True)
    iahrl_sr = per_episode(rows["iahrl"], "success") if rows.get("iahrl") else None
    stats = {m: method_stats(runs, iahrl_sr if m != "iahrl" else None) for m, runs in rows.items()}
    keys = ["AR", "AS", "SR", "CR", "AR_std", "AS_std", "SR_std", "CR_std", "seeds", "episodes",
            "SR_lo", "SR_hi", "CR_lo", "CR_hi", "AS_lo", "AS_hi", "paired_dSR", "paired_p"]
    with open(os.path.join(results_dir, task + ".csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method"] + keys)
        for method, st in stats.items():
            w.writerow([method] + ["" if st.get(k) is None else
                                   ("%d" % st[k] if k in ("seeds", "episodes") else "%.4g" % st[k]) for k in keys])
    with open(os.path.join(results_dir, task + "_runs.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "seed", "AR", "AS", "SR", "CR", "policy", "wall_s"])
        for method, runs in rows.items():
            for r in runs:
                w.writerow([method, r["seed"]] + ["%.4f" % r[k] for k in ("AR", "AS", "SR", "CR")] +
                           [r["policy"], r.get("wall_s", "")])
    with open(os.path.join(results_dir, task + ".md"), "w") as f:
        f.write("SR, CR: mean over seeds [95% interval: Wilson over the episodes for one seed, else normal over "
                "the per-episode means across seeds]; AS: mean [95% interval]; ± the standard deviation over seeds. "
                "Paired: IAHRL's success rate minus the method's on the same episodes, with the p-value of a "
                "two-sided sign-flip permutation test. oracle is privileged (it re-simulates every behaviour) and "
                "bounds what a high level can win; oracle_frozen re-simulates every behaviour on the traffic "
                "frozen at the decision (no later insertions, no speed noise): what the current state alone "
                "allows. Both run the first of the others' episodes only (their episodes column).\n\n")
        f.write("| method | AR | AS | SR | CR | seeds | episodes | paired ΔSR (p) |\n"
                "|---|---:|---:|---:|---:|---:|---:|---:|\n")
        for method, st in stats.items():
            if "SR_lo" in st:
                sr = "%.2f [%.2f, %.2f]" % (st["SR"], st["SR_lo"], st["SR_hi"])
                cr = "%.2f [%.2f, %.2f]" % (st["CR"], st["CR_lo"], st["CR_hi"])
                steps = "%.1f [%.0f, %.0f]" % (st["AS"], st["AS_lo"], st["AS_hi"])
            else:  # a run kept from before per-episode records
                sr, cr, steps = "%.2f" % st["SR"], "%.2f" % st["CR"], "%.1f" % st["AS"]
            if st["seeds"] > 1:
                sr += " ± %.2f" % st["SR_std"]
                cr += " ± %.2f" % st["CR_std"]
            paired = "—" if st["paired_dSR"] is None else "%+.2f (p %.3g)" % (st["paired_dSR"], st["paired_p"])
            f.write("| %s | %.1f | %s | %s | %s | %d | %d | %s |\n" %
                    (method, st["AR"], steps, sr, cr, st["seeds"], st["episodes"], paired))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    if curves and "greedy" in curves:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4))
        for label, c in curves["greedy"].items():
            xs = [p[0] for p in c]
            axes[0].plot(xs, [p[1] for p in c], marker="o", label=label)
            axes[1].plot(xs, [p[4] for p in c], marker="o", label=label)
        for m, sr in curves["baselines"].items():
            if m.startswith("always_") or m in ORACLES or m == "h_random":
                axes[0].axhline(sr, linestyle="--", linewidth=1, color="black" if m in ORACLES else "grey")
                axes[0].annotate(m + " (evaluation episodes)", (0, sr), fontsize=7, va="bottom")
        axes[0].set_ylabel("success rate (greedy, calibration episodes)")
        axes[0].set_ylim(0, 1.02)
        axes[1].set_ylabel("average steps (greedy, calibration episodes)")
        for ax in axes:
            ax.set_xlabel("environment steps")
            ax.set_title(task)
        axes[0].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(results_dir, task + "_learning.png"), dpi=100)
        plt.close(fig)
    elif curves:
        # Trailing means over the last 50 training episodes: return and success rate.
        fig, axes = plt.subplots(1, 2, figsize=(12, 4))
        for label, c in curves.items():
            if not c:
                continue
            xs, returns, successes = zip(*c)
            for ax, ys in zip(axes, (returns, [float(v) for v in successes])):
                ax.plot(xs, [statistics.mean(ys[max(0, i - 49):i + 1]) for i in range(len(ys))], label=label)
        axes[0].set_ylabel("episode return (training, mean of 50)")
        axes[1].set_ylabel("success rate (training, mean of 50)")
        axes[1].set_ylim(0, 1)
        for ax in axes:
            ax.set_xlabel("environment steps")
            ax.set_title(task)
        axes[0].legend()
        fig.tight_layout()
        fig.savefig(os.path.join(results_dir, task + "_learning.png"), dpi=100)
        plt.close(fig)


def write_summary(results_dir):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    tasks = [t for t in TASKS if os.path.exists(os.path.join(results_dir, t + ".csv"))]
    if not tasks:
        return
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for ax, key in zip(axes, ("SR", "CR")):
        width = 0.8 / len(METHODS)
        for mi, method in enumerate(METHODS):
            vals, errs = [], []
            for t in tasks:
                with open(os.path.join(results_dir, t + ".csv")) as f:
                    row = next((r for r in csv.DictReader(f) if r["method"] == method), None)
                vals.append(float(row[key]) if row else 0.0)
                errs.append(float(row[key + "_std"]) if row else 0.0)
            ax.bar([i + mi * width for i in range(len(tasks))], vals, width, yerr=errs, label=method)
        ax.set_xticks([i + 0.4 - width / 2 for i in range(len(tasks))])
        ax.set_xticklabels(tasks)
        ax.set_ylabel(key)
        ax.set_ylim(0, 1)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=len(METHODS))
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    fig.savefig(os.path.join(results_dir, "summary.png"), dpi=120)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--task", choices=TASKS)
    p.add_argument("--method", choices=METHODS)
    p.add_argument("--all", action="store_true", help="every task x method")
    p.add_argument("--seeds", type=int, default=None,
                   help="seeds 0..N-1 per learning and random method (sumo is deterministic: one run); the "
                        "tables then report seeds 0..N-1 only. Default: seed 0, and the tables report every "
                        "finished seed")
    p.add_argument("--first-seed", type=int, default=0,
                   help="run seeds K..N-1 of --seeds N only (the tables still report every finished seed of "
                        "0..N-1): two calls with disjoint seeds share the cores without training one seed twice")
    p.add_argument("--steps", type=int, default=150000, help="training steps per seed")
    p.add_argument("--episodes", type=int, default=200, help="evaluation episodes per run")
    p.add_argument("--oracle-episodes", type=int, default=100,
                   help="evaluation episodes of the oracle (the first of the others' episodes; it re-simulates "
                        "every decision, ~10x the steps)")
    p.add_argument("--curve-every", type=int, default=50000,
                   help="learning curve: evaluate the policy greedily every this many training steps (0: no curve)")
    p.add_argument("--curve-episodes", type=int, default=50,
                   help="learning curve: calibration episodes per point (seeds 7000000...)")
    p.add_argument("--shipped-seed0", action="store_true",
                   help="seed 0 of iahrl/hctrl evaluates the shipped bringup/policies file (trained by "
                        "bringup/train/<task>_<method>.yaml: seed 0, 150K steps, with the results table's --set "
                        "(README, Results)) instead of training again")
    p.add_argument("--force", action="store_true", help="redo runs that are already finished")
    p.add_argument("--report", action="store_true",
                   help="run nothing: rewrite the tables and plots from the finished runs")
    p.add_argument("--set", action="append", default=[], metavar="COMPONENT.PARAM=VALUE",
                   help="a parameter of every training and evaluation graph of the call (repeatable; "
                        "needs --variant)")
    p.add_argument("--variant", default="",
                   help="the name of the call's --set settings, in every run name of the call")
    p.add_argument("--actors", type=int, default=0,
                   help="train with N actor containers and one learner (bringup/train/<task>_<method>_"
                        "distributed.yaml); 0: one container. The runs are a variant of their own (actors<N>)")
    p.add_argument("--results", default="results",
                   help="the results folder: its runs/ keeps every finished run's record")
    p.add_argument("--tables", default="",
                   help="where the call writes the tables and figures (default: --results); a lever's "
                        "variant can keep its own (e.g. results/levers/utd12) beside the shared runs")
    p.add_argument("--build", default="build")
    a = p.parse_args()
    if a.actors < 0:
        p.error("--actors must be >= 0")
    if a.actors:
        a.variant = (a.variant + "." if a.variant else "") + "actors%d" % a.actors
    if not a.all and not a.task:
        p.error("--task (with --method, or all methods) or --all")
    if a.seeds is not None and a.seeds < 1:
        p.error("--seeds must be >= 1")
    if a.first_seed < 0 or (a.first_seed and (a.seeds is None or a.first_seed >= a.seeds)):
        p.error("--first-seed K needs --seeds N with 0 <= K < N")
    if a.set and not a.variant:
        p.error("--set changes the graph: name the variant with --variant, so its runs are kept apart")
    if a.variant and not re.fullmatch(r"[A-Za-z0-9.]+", a.variant):
        p.error("--variant: letters, digits and dots only (it is part of file names)")
    for kv in a.set:
        if not re.fullmatch(r"[A-Za-z_][\w]*\.[\w.]+=.+", kv):
            p.error("--set %s: expected COMPONENT.PARAM=VALUE" % kv)
    iahrl = os.path.join(a.build, "bin", "iahrl")
    if not a.report and not os.access(iahrl, os.X_OK):
        sys.exit("%s not found: build first (tools/quickstart.sh test, or cmake --build build)" % iahrl)
    tables = a.tables or a.results
    tasks = TASKS if a.all else [a.task]
    for task in tasks:
        methods = methods_of(task) if (a.all or not a.method) else [a.method]
        if a.method and a.method not in methods_of(task):
            p.error("%s has no method %s" % (task, a.method))
        for method in methods if not a.report else []:
            for seed in seeds_to_run(method, a):
                run(iahrl, task, method, seed, a)
        rows = finished_runs(a, task)
        if not rows:
            continue
        for records in rows.values():
            for record in records:
                keep(record, a)
        write_task(tables, task, rows, learning_curves(a, task, rows))
        print(open(os.path.join(tables, task + ".md")).read())
    write_summary(tables)


if __name__ == "__main__":
    main()
