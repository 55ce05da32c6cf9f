#!/usr/bin/env python3
"""Prints the results table (Markdown) from results/<task>.csv, written by tools/experiment.py, with
the paper's success / collision rates beside ours. Learning methods show the mean and standard
deviation over their seeds. always_k (behaviour k throughout) and the privileged oracles (oracle: the episode's own future;
oracle_frozen: the traffic frozen at each decision) have no counterpart in the paper.

    tools/results_table.py [RESULTS_DIR]     (default: results)
"""
import csv
import os
import sys

TASKS = ["three_way", "four_way", "five_way", "roundabout", "lane_change"]
METHODS = ["random", "h_random", "always_0", "always_1", "always_2", "sumo", "hctrl", "iahrl", "oracle",
           "oracle_frozen"]
# SR / CR in the paper (CARLA); "sumo" stands for the paper's CARLA autopilot.
PAPER = {
    "random": [(0.57, 0.01), (0.65, 0.06), (0.54, 0.03), (0.02, 0.05), (0.47, 0.53)],
    "h_random": [(0.85, 0.15), (0.79, 0.21), (0.83, 0.17), (0.39, 0.52), (0.58, 0.42)],
    "sumo": [(0.84, 0.16), (0.41, 0.48), (0.57, 0.31), (0.21, 0.64), None],
    "hctrl": [(0.85, 0.15), (0.89, 0.10), (0.95, 0.04), (0.86, 0.12), (0.81, 0.19)],
    "iahrl": [(0.96, 0.03), (0.95, 0.05), (0.97, 0.03), (0.98, 0.01), (1.00, 0.00)],
}


def main(directory):
    print("| task | method | seeds | episodes | AR | AS | SR [95% CI] | CR [95% CI] | IAHRL − method, SR (p) | paper SR / CR |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for ti, task in enumerate(TASKS):
        path = os.path.join(directory, task + ".csv")
        if not os.path.exists(path):
            continue
        with open(path) as f:
            rows = {r["method"]: r for r in csv.DictReader(f)}
        for method in METHODS:
            if method not in rows:
                continue
            r = rows[method]
            seeds = int(r["seeds"])

            def cell(key, digits):
                text = "%.*f" % (digits, float(r[key]))
                if r.get(key + "_lo"):
                    text += " [%.*f, %.*f]" % (digits, float(r[key + "_lo"]), digits, float(r[key + "_hi"]))
                return text + (" ± %.*f" % (digits, float(r[key + "_std"])) if seeds > 1 else "")

            paper = PAPER[method][ti] if method in PAPER else None
            ref = "%.2f / %.2f" % paper if paper else "—"
            paired = "—"
            if r.get("paired_dSR"):
                paired = "%+.2f (%.2g)" % (float(r["paired_dSR"]), float(r["paired_p"]))
            print("| %s | %s | %d | %s | %.1f | %.1f | %s | %s | %s | %s |" %
                  (task, method, seeds, r.get("episodes", ""), float(r["AR"]), float(r["AS"]), cell("SR", 2),
                   cell("CR", 2), paired, ref))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results")
