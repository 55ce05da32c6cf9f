#!/usr/bin/env python3
"""Where a training step's time goes: runs the training graph of each task (bringup/train/
<task>_<method>.yaml) for --steps environment steps with the container profiling
(IAHRL_PROFILE_DIR), and prints per task the wall time per environment step split by stage:
each component's callbacks (per topic; a join's work shows on the topic that completed the step),
the stages timed inside them (SUMO's step and reset, the Frenet planning, the prediction, a SAC
update, the forward pass), and the time no callback was running (DDS hand-offs, wake-ups, idle;
with the training graphs' two executor threads, callbacks overlap, so their sum can exceed the
wall time).

The SAC warm-up is shortened to one batch (--warmup, default 128 transitions) so that updates
run during the measurement; every other parameter is the training bringup's. Runs go to a
temporary directory (checkpoints included) and are removed; loopback only, a DDS domain of its
own.

With --against KEY=VALUE (repeatable) every task also runs with those settings, right after
its first run, and a last table puts the two side by side (steps/s and the ratio), so a change
that has a switch is measured before and after in one call; --set KEY=VALUE applies to both.
A key container.KEY sets a container key of the bringup (e.g. container.wake=eager) in every
container instead of a component parameter.

usage: tools/bench/step_profile.py [--tasks four_way,...] [--method iahrl|hctrl]
                                   [--steps N] [--warmup N] [--build DIR]
                                   [--set KEY=VALUE ...] [--against KEY=VALUE ...]
"""

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TASKS = ["three_way", "four_way", "five_way", "roundabout", "lane_change"]


def with_container_keys(bringup, keys, tmp):
    """A copy of `bringup` in `tmp` with container keys (e.g. wake) overridden in every container;
    params_file paths made absolute so the copy loads from anywhere."""
    import yaml
    doc = yaml.safe_load(bringup.read_text())
    for c in doc.get("containers", []):
        c.update(keys)
        for comp in c.get("components", []):
            if "params_file" in comp:
                comp["params_file"] = str((bringup.parent / comp["params_file"]).resolve())
    out = Path(tmp) / bringup.name
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    return out


def run(task, method, steps, warmup, build, sets=()):
    bringup = ROOT / "bringup" / "train" / f"{task}_{method}.yaml"
    container_keys = {kv.split("=", 1)[0][len("container."):]: kv.split("=", 1)[1]
                      for kv in sets if kv.startswith("container.")}
    sets = [kv for kv in sets if not kv.startswith("container.")]
    with tempfile.TemporaryDirectory(prefix="iahrl_profile_") as tmp:
        if container_keys:
            bringup = with_container_keys(bringup, container_keys, tmp)
        env = dict(os.environ, IAHRL_PROFILE_DIR=tmp, ROS_LOCALHOST_ONLY="1",
                   ROS_DOMAIN_ID=str(150 + os.getpid() % 30), SUMO_HOME="/usr/share/sumo")
        cmd = [str(build / "bin" / "iahrl"), "launch", str(bringup),
               "--set", f"decision.train_steps={steps}",
               "--set", f"decision.sac.warmup={warmup}",
               "--set", "decision.checkpoint_every=0",
               "--set", f"decision.checkpoint={tmp}/run.ckpt",
               "--set", f"decision.policy_file={tmp}/run.policy",
               "--set", "decision.resume=false"]
        for kv in sets:
            cmd += ["--set", kv]
        t0 = time.monotonic()
        p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        wall = time.monotonic() - t0
        if p.returncode != 0:
            sys.exit(f"step_profile: {task}: the training graph failed ({p.returncode}):\n"
                     + p.stderr[-2000:])
        rows = []
        for f in Path(tmp).glob("*.profile.csv"):
            with open(f) as fh:
                rows += list(csv.DictReader(fh))
        if not rows:
            sys.exit(f"step_profile: {task}: no profile written")
        return rows, wall


def steps_per_s(rows):
    span = next(int(r["total_ns"]) for r in rows if r["what"] == "span")
    steps = next(int(r["count"]) for r in rows
                 if r["component"] == "/sim" and r["what"] == "callback /control/command")
    return steps / (span / 1e9)


def summary_row(task, rows):
    """One line of the cross-task summary: µs per environment step by stage."""
    span = next(int(r["total_ns"]) for r in rows if r["what"] == "span")
    busy = next(int(r["total_ns"]) for r in rows if r["what"] == "busy")
    steps = next(int(r["count"]) for r in rows
                 if r["component"] == "/sim" and r["what"] == "callback /control/command")

    def us(component, what):
        return sum(int(r["total_ns"]) for r in rows
                   if r["component"] == component and r["what"] == what) / 1e3 / steps

    def callbacks(component):
        return sum(int(r["total_ns"]) for r in rows if r["component"] == component
                   and r["what"].startswith("callback")) / 1e3 / steps

    sumo = us("/sim", "stage sumo.step")
    cells = [f"{steps / (span / 1e9):.0f}", f"{span / 1e3 / steps:.0f}", f"{sumo:.0f}",
             f"{callbacks('/sim') - sumo:.0f}", f"{us('/sim', 'stage sumo.reset'):.0f}",
             f"{callbacks('/route'):.0f}", f"{callbacks('/predictor'):.0f}",
             f"{us('/imagination', 'stage frenet.plan'):.0f}",
             f"{callbacks('/imagination') - us('/imagination', 'stage frenet.plan'):.0f}",
             f"{us('/decision', 'stage sac.update'):.0f}",
             f"{us('/decision', 'stage sac.forward'):.0f}",
             f"{callbacks('/decision') - us('/decision', 'stage sac.update') - us('/decision', 'stage sac.forward'):.0f}",
             f"{callbacks('/controller'):.0f}", f"{(span - busy) / 1e3 / steps:.0f}"]
    return f"| {task} | " + " | ".join(cells) + " |"


SUMMARY_HEAD = (
    "| task | steps/s | wall µs/step | SUMO step | rest of the bridge (reset, publishing) "
    "| of which reset | route (OMPL, per episode) | prediction | Frenet planning "
    "| rest of imagination | SAC update | SAC forward | rest of decision | controller "
    "| no callback running |\n|---|" + "---:|" * 14)


def table(task, rows, launch_s):
    span = next(int(r["total_ns"]) for r in rows if r["what"] == "span")
    busy = next(int(r["total_ns"]) for r in rows if r["what"] == "busy")
    steps = next((int(r["count"]) for r in rows
                  if r["component"] == "/sim" and r["what"] == "callback /control/command"), 0)
    if steps == 0:
        sys.exit(f"step_profile: {task}: the bridge handled no command")
    out = [f"### {task}: {steps} environment steps, {span / 1e9:.1f} s from the first callback "
           f"to the last ({steps / (span / 1e9):.0f} steps/s; the launch took {launch_s:.1f} s)",
           "",
           "| component | stage | µs per step | calls per step | longest ms |",
           "|---|---|---:|---:|---:|"]
    callbacks = 0
    body = [r for r in rows if r["what"] not in ("span", "busy")]
    body.sort(key=lambda r: (r["component"], not r["what"].startswith("callback"), r["what"]))
    for r in body:
        per_step = int(r["total_ns"]) / 1e3 / steps
        if r["what"].startswith("callback"):
            callbacks += int(r["total_ns"])
            name = r["what"][len("callback "):]
        else:
            name = "  ↳ " + r["what"][len("stage "):]
        out.append(f"| {r['component']} | {name} | {per_step:.1f} | "
                   f"{int(r['count']) / steps:.3f} | {int(r['max_ns']) / 1e6:.2f} |")
    out.append(f"| all callbacks (summed over the executor's threads) | | "
               f"{callbacks / 1e3 / steps:.1f} | | |")
    out.append(f"| some callback running | | {busy / 1e3 / steps:.1f} | | |")
    out.append(f"| no callback running (DDS hand-offs, wake-ups, idle) | | "
               f"{(span - busy) / 1e3 / steps:.1f} | | |")
    out.append(f"| **wall** | | **{span / 1e3 / steps:.1f}** | | |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", default=",".join(TASKS))
    ap.add_argument("--method", default="iahrl", choices=["iahrl", "hctrl"])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--warmup", type=int, default=128)
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a bringup setting for every run (iahrl launch --set)")
    ap.add_argument("--against", action="append", default=[], metavar="KEY=VALUE",
                    help="also run each task with this setting and compare")
    a = ap.parse_args()
    for kv in a.set + a.against:
        if "=" not in kv:
            sys.exit(f"step_profile: '{kv}' is not KEY=VALUE")
    tasks = a.tasks.split(",")
    for t in tasks:
        if t not in TASKS:
            sys.exit(f"step_profile: unknown task '{t}' (one of {', '.join(TASKS)})")
    print(f"Per-step profile of training {a.method} ({a.steps} environment steps per task, "
          f"SAC warm-up {a.warmup} transitions)\n")
    summary, pairs = [], []
    other = " ".join(a.against)
    for t in tasks:
        rows, wall = run(t, a.method, a.steps, a.warmup, Path(a.build), a.set)
        print(table(t, rows, wall))
        print()
        sys.stdout.flush()
        summary.append(summary_row(t, rows))
        if a.against:
            alt, alt_wall = run(t, a.method, a.steps, a.warmup, Path(a.build), a.set + a.against)
            print(table(f"{t} ({other})", alt, alt_wall))
            print()
            sys.stdout.flush()
            summary.append(summary_row(f"{t} ({other})", alt))
            pairs.append((t, steps_per_s(rows), steps_per_s(alt)))
    print("Summary: µs per environment step (callbacks overlap on the two executor threads, so "
          "the stages can add up to more than the wall time)\n")
    print(SUMMARY_HEAD)
    print("\n".join(summary))
    if pairs:
        print(f"\nAs set vs with {other}, steps/s measured in this call\n")
        print(f"| task | steps/s | steps/s with {other} | ratio |\n|---|---:|---:|---:|")
        for t, base, alt in pairs:
            print(f"| {t} | {base:.0f} | {alt:.0f} | {base / alt:.2f} |")


if __name__ == "__main__":
    main()
