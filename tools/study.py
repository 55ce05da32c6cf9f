#!/usr/bin/env python3
"""The paper's sensitivity studies: robustness to imagination error and the imagination horizon.

    tools/study.py sigma_xy  [--methods iahrl,hctrl,h_random] [--seeds 2] [--steps 150000] [--episodes 200]
    tools/study.py horizon_k [--methods iahrl] [--seeds 2] ...
    tools/study.py sigma_xy --report        # only rewrite results/sigma_xy.{csv,md,png}

Each point of a study is one call of tools/experiment.py with the point's graph settings
(--set, under a --variant of its own: training and evaluation both run with them), its runs kept
under results/studies/<study>/<variant>/. The study's table, results/<study>.csv and .md, gives
per point and method the mean over training seeds of SR, CR, AS and AR, the standard deviation
over seeds and a 95% interval over the evaluation episodes, beside the paper's number; the figure
is results/<study>.png.

sigma_xy (paper, Table: five-way intersection): i.i.d. Gaussian noise of standard deviation
sigma on every predicted x and y of the surrounding vehicles (perception::Predictor's
noise_sigma_m), in training and in evaluation (the paper trains with it). The noisy predictions
feed both levels: the Frenet planner's collision checks and the high level's observation, so
H-RANDOM (no learning) shows what the noise does to the low level alone.

horizon_k (paper, figure: four-way intersection): the high level sees K points of every imagined
behaviour and predicted vehicle (K = 1: the current position only; 0.5 s apart; the default is
6). The low level is held fixed across the sweep: its collision checks read the first 6 points
of each prediction (imagination.obstacle_points) whatever K is, and the predictor and the
imagination carry max(K, 6) points so the high level's K points are real ones.

Each experiment.py call takes a DDS domain no other on the host holds (experiment.py,
experiment_domain), so two studies can run side by side; IAHRL_EXPERIMENT_DOMAIN pins one.
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import experiment  # noqa: E402  (the intervals and the run records)


def sigma_sets(sigma):
    return ["predictor.noise_sigma_m=%g" % sigma]


def horizon_sets(k):
    carried = max(k, 6)
    return ["decision.points=%d" % k, "predictor.points=%d" % carried,
            "imagination.imagined_points=%d" % carried, "imagination.obstacle_points=6"]


STUDIES = {
    "sigma_xy": {
        "task": "five_way", "label": "sigma_xy (m)", "points": [0.0, 0.1, 0.3, 0.5, 1.0],
        "variant": lambda v: "sigma%g" % v, "sets": sigma_sets, "methods": ["iahrl", "hctrl", "h_random"],
        # the paper's IAHRL row per sigma: SR, CR, AS (Table "imagination errors", five-way)
        "paper": {0.0: (0.97, 0.03, 303.3), 0.1: (0.89, 0.11, 318.3), 0.3: (0.86, 0.14, 326.1),
                  0.5: (0.86, 0.13, 323.7), 1.0: (0.78, 0.22, 321.0)},
    },
    "horizon_k": {
        "task": "four_way", "label": "imagination horizon K (points)", "points": [1, 3, 6, 9, 12],
        "variant": lambda v: "k%d" % v, "sets": horizon_sets, "methods": ["iahrl"],
        "paper": {},  # a figure without numbers: K = 1 and 3 reckless, >= 6 held
    },
}


def point_dir(results, study, variant):
    return os.path.join(results, "studies", study, variant)


def run_point(st, study, value, method, a):
    variant = st["variant"](value)
    cmd = [sys.executable, os.path.join(HERE, "experiment.py"), "--task", st["task"], "--method", method,
           "--seeds", str(a.seeds), "--steps", str(a.steps), "--episodes", str(a.episodes), "--curve-every", "0",
           "--variant", variant, "--results", point_dir(a.results, study, variant), "--build", a.build]
    for kv in st["sets"](value):
        cmd += ["--set", kv]
    sys.stderr.write("%s %s = %s: %s\n" % (study, st["label"], value, method))
    rc = subprocess.call(cmd, stdout=subprocess.DEVNULL)
    if rc != 0:
        sys.exit("%s failed (exit %d)" % (" ".join(cmd), rc))


def records(a, study, variant, task, method):
    """The kept records of one point and method, one per seed (the study's budget only)."""
    runs = os.path.join(point_dir(a.results, study, variant), "runs")
    out = []
    for seed in range(1000):
        name = experiment.run_name(task, method, seed, variant)
        steps = a.steps if method in experiment.LEARNING else 0
        r = experiment.load_json(os.path.join(runs, "%s%s.json" % (name, "_%d" % steps if steps else "")))
        if r is not None and r.get("episodes") == a.episodes:
            out.append(r)
    return out


def report(a, study):
    st = STUDIES[study]
    rows = []
    for value in st["points"]:
        variant = st["variant"](value)
        for method in st["methods"]:
            rs = records(a, study, variant, st["task"], method)
            if not rs:
                continue
            s = experiment.method_stats(rs, None)
            paper = st["paper"].get(value) if method == "iahrl" else None
            rows.append({"point": value, "method": method, "seeds": s["seeds"], "episodes": s["episodes"],
                         "SR": s["SR"], "SR_std": s["SR_std"], "SR_lo": s.get("SR_lo"), "SR_hi": s.get("SR_hi"),
                         "CR": s["CR"], "CR_std": s["CR_std"], "AS": s["AS"], "AR": s["AR"],
                         "seed_SR": " ".join("%.3f" % r["SR"] for r in rs),
                         "paper_SR": paper[0] if paper else None, "paper_CR": paper[1] if paper else None,
                         "paper_AS": paper[2] if paper else None})
    if not rows:
        sys.exit("%s: no finished runs under %s" % (study, os.path.join(a.results, "studies", study)))
    keys = ["point", "method", "seeds", "episodes", "SR", "SR_std", "SR_lo", "SR_hi", "CR", "CR_std", "AS", "AR",
            "seed_SR", "paper_SR", "paper_CR", "paper_AS"]
    base = os.path.join(a.results, study)
    with open(base + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in rows:
            w.writerow(["" if r[k] is None else ("%.4g" % r[k] if isinstance(r[k], float) else r[k]) for k in keys])
    with open(base + ".md", "w") as f:
        f.write("%s, %s: SR and CR the mean over training seeds [95%% interval over the per-episode means] "
                "± the standard deviation over seeds; AS the mean steps; the paper's IAHRL beside.\n\n"
                % (study, st["task"]))
        f.write("| %s | method | SR | CR | AS | AR | seeds × episodes | SR per seed | paper SR / CR / AS |\n"
                "|---:|---|---:|---:|---:|---:|---:|---|---:|\n" % st["label"])
        for r in rows:
            sr = "%.2f" % r["SR"]
            if r["SR_lo"] is not None:
                sr += " [%.2f, %.2f]" % (r["SR_lo"], r["SR_hi"])
            if r["seeds"] > 1:
                sr += " ± %.2f" % r["SR_std"]
            paper = "—" if r["paper_SR"] is None else "%.2f / %.2f / %.1f" % (r["paper_SR"], r["paper_CR"], r["paper_AS"])
            f.write("| %g | %s | %s | %.2f | %.1f | %.1f | %d × %d | %s | %s |\n" %
                    (r["point"], r["method"], sr, r["CR"], r["AS"], r["AR"], r["seeds"], r["episodes"], r["seed_SR"],
                     paper))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return rows
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for method in st["methods"]:
        pts = [r for r in rows if r["method"] == method]
        if not pts:
            continue
        xs = [r["point"] for r in pts]
        for ax, key in zip(axes, ("SR", "CR")):
            ax.errorbar(xs, [r[key] for r in pts], yerr=[r[key + "_std"] for r in pts], marker="o", capsize=3,
                        label=method + " (± sd over seeds)")
    if st["paper"]:
        xs = sorted(st["paper"])
        axes[0].plot(xs, [st["paper"][x][0] for x in xs], "k--", marker="s", label="paper IAHRL")
        axes[1].plot(xs, [st["paper"][x][1] for x in xs], "k--", marker="s", label="paper IAHRL")
    for ax, key in zip(axes, ("success rate", "collision rate")):
        ax.set_xlabel(st["label"])
        ax.set_ylabel(key)
        ax.set_ylim(0, 1.02)
        ax.set_title("%s: %s" % (study, st["task"]))
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(base + ".png", dpi=100)
    plt.close(fig)
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("study", choices=sorted(STUDIES))
    p.add_argument("--methods", help="comma-separated (default: the study's)")
    p.add_argument("--points", help="comma-separated subset of the study's points (default: all)")
    p.add_argument("--seeds", type=int, default=2, help="training seeds 0..N-1 per point and learning method")
    p.add_argument("--steps", type=int, default=150000, help="training steps per run (the paper's budget)")
    p.add_argument("--episodes", type=int, default=200, help="evaluation episodes per run (seeds 1000000...)")
    p.add_argument("--report", action="store_true", help="run nothing: rewrite the table and figure")
    p.add_argument("--results", default="results")
    p.add_argument("--build", default="build")
    a = p.parse_args()
    st = STUDIES[a.study]
    methods = a.methods.split(",") if a.methods else st["methods"]
    for m in methods:
        if m not in st["methods"]:
            p.error("%s has no method %s (it has %s)" % (a.study, m, ", ".join(st["methods"])))
    points = st["points"]
    if a.points:
        wanted = [float(x) for x in a.points.split(",")]
        points = [v for v in st["points"] if float(v) in wanted]
        if len(points) != len(wanted):
            p.error("--points: the study's points are %s" % ", ".join("%g" % v for v in st["points"]))
    if not a.report:
        for value in points:
            for method in methods:
                run_point(st, a.study, value, method, a)
    report(a, a.study)
    print(open(os.path.join(a.results, a.study + ".md")).read())


if __name__ == "__main__":
    main()
