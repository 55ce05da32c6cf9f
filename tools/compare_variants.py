#!/usr/bin/env python3
"""Paired comparison of one method under two variants on the same evaluation episodes, from the
run records tools/experiment.py keeps (<results>/runs/<task>_<method>[_<variant>]_s<seed>[_<steps>].json).

    tools/compare_variants.py --task five_way --method always_0 \
        --a results/lanes_setup/runs: --b results/levers/runs:signals
    tools/compare_variants.py --task five_way --method iahrl --seeds 3 \
        --a results/lanes_setup/runs:cp8 --b results/levers/runs:signals

Each side is DIR:VARIANT (an empty variant: the plain runs); --b-method compares another method
on side B (e.g. the frozen oracle against always-go under one variant). For a learned method
every seed's run at --steps (default 150000; side B at --b-steps where given) is read; the
per-episode success is averaged over the seeds, as tools/experiment.py's tables do, and B - A is
tested with the same two-sided sign-flip
permutation test. Prints SR (and the spread over seeds) for both sides, the paired difference
with its p-value and the number of episodes both sides ran.
"""

import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import experiment  # noqa: E402  (the tables' run names and paired test)


def load(side, task, method, seeds, steps):
    root, _, variant = side.partition(":")
    runs = []
    for seed in range(seeds):
        name = experiment.run_name(task, method, seed, variant)
        if method in experiment.LEARNING:
            name += "_%d" % steps
        path = os.path.join(root, name + ".json")
        if not os.path.exists(path):
            sys.exit("%s: no such run record" % path)
        with open(path) as f:
            runs.append(json.load(f))
    return runs


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", required=True, choices=experiment.TASKS)
    p.add_argument("--method", required=True, choices=experiment.METHODS)
    p.add_argument("--a", required=True, metavar="DIR:VARIANT", help="the reference side")
    p.add_argument("--b", required=True, metavar="DIR:VARIANT", help="the side compared with it")
    p.add_argument("--b-method", choices=experiment.METHODS, help="side B's method (default: --method)")
    p.add_argument("--seeds", type=int, default=1, help="seeds 0..N-1 on both sides")
    p.add_argument("--b-seeds", type=int, help="side B's seeds (default: --seeds)")
    p.add_argument("--steps", type=int, default=150000, help="training steps of a learned method's runs")
    p.add_argument("--b-steps", type=int, help="side B's training steps (default: --steps), e.g. a longer "
                                                "training against the paper's budget")
    a = p.parse_args()
    b_method = a.b_method or a.method
    b_seeds = a.b_seeds if a.b_seeds is not None else a.seeds
    if a.seeds < 1 or b_seeds < 1:
        sys.exit("--seeds and --b-seeds must be at least 1")
    sides = {"A": load(a.a, a.task, a.method, a.seeds, a.steps),
             "B": load(a.b, a.task, b_method, b_seeds, a.b_steps or a.steps)}
    names = {"A": "%s %s" % (a.method, a.a), "B": "%s %s" % (b_method, a.b)}
    for k, runs in sides.items():
        srs = [r["SR"] for r in runs]
        spread = " ± %.3f" % statistics.stdev(srs) if len(srs) > 1 else ""
        print("%s %-38s SR %.3f%s (%s)" % (k, names[k], statistics.mean(srs), spread,
                                           ", ".join("%.3f" % s for s in srs)))
    diff, pv, n = experiment.paired_test(experiment.per_episode(sides["B"], "success"),
                                         experiment.per_episode(sides["A"], "success"))
    if n == 0:
        sys.exit("the two sides share no evaluation episode")
    print("B - A, paired over %d episodes: %+.3f (p %.2g)" % (n, diff, pv))


if __name__ == "__main__":
    main()
