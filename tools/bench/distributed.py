#!/usr/bin/env python3
"""Distributed training's throughput, measured in one call on this machine:

1. Environment steps/s of the training graph of --task/--method: one container
   (bringup/train/<task>_<method>.yaml) against one learner and N actors
   (bringup/train/<task>_<method>_distributed.yaml, --set actor.replicas=N) for each N of
   --actors. Each configuration runs twice, for --short and --long environment steps (the
   learner's train_steps end the launch), and the rate is the difference: (long - short) /
   (wall(long) - wall(short)), so start-up and SUMO's first reset cancel. Also the CPU time
   (user + sys of the launch and its containers) per 1000 steps.
2. The learner's capacity: the transitions of a one-actor run, recorded (`iahrl bag record
   /decision/transitions`), replayed R times faster than recorded (`iahrl bag play --rate R`)
   into a learner alone, at the default update-to-data ratio (one update per transition), for
   each R of --rates and each network precision of --precisions. The learner keeps up when it
   has every replayed transition (the player's reliable writer keeps 10 samples: a learner that
   falls further behind loses the older ones, counted as lost); the table gives the offered
   transitions/s and the actors (at one actor's measured rate) that stands for.
   The learner is the distributed bringup's own (`iahrl container FILE learner`).

Prints two tables; loopback only, a DDS domain of its own (ROS_DOMAIN_ID, default 150 + pid % 30); the runs
live in a temporary directory, removed at the end.

    tools/bench/distributed.py [--task three_way] [--method iahrl] [--actors 1,2,4]
                               [--short 10000] [--long 60000] [--rates 4,8,10,16,32]
                               [--precisions float64,float32] [--build build]
"""
import argparse
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

FINAL = re.compile(r"trained for (\d+) steps \((\d+) updates(?:, (\d+) transitions from (\d+) actors, (\d+) lost)?")
SAVED = re.compile(r"checkpoint \S+ at (\d+) updates, (\d+) steps \([^)]*\); (\d+) transitions from (\d+) actors, (\d+) lost")


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def train(iahrl, bringup, sets, steps, work, tag):
    """Wall seconds, CPU seconds and the learner's last line of one training launch."""
    log = os.path.join(work, tag + ".log")
    args = [iahrl, "launch", bringup] + sets + [
        "--set", "decision.checkpoint=%s/%s.ckpt" % (work, tag),
        "--set", "decision.policy_file=%s/%s.policy" % (work, tag)]
    args += ["--set", "%s.train_steps=%d" % ("/decision" if "_distributed" in bringup else "decision", steps)]
    cpu0, t0 = children_cpu(), time.monotonic()
    with open(log, "w") as out:
        rc = subprocess.call(args, stdout=out, stderr=subprocess.STDOUT)
    wall, cpu = time.monotonic() - t0, children_cpu() - cpu0
    text = open(log).read()
    m = FINAL.search(text)
    if rc != 0 or not m:
        sys.exit("%s failed (exit %d): see %s" % (" ".join(args), rc, log))
    return wall, cpu, m


def replay(iahrl, bag, rate, precision, work, bringup):
    """The distributed bringup's learner container alone, fed the recorded transitions `rate`
    times faster than recorded."""
    for leftover in ("replay.ckpt", "replay.ckpt.actors"):
        if os.path.exists(os.path.join(work, leftover)):
            os.remove(os.path.join(work, leftover))
    log = os.path.join(work, "replay_%s_%g.log" % (precision, rate))
    with open(log, "w") as out:
        learner = subprocess.Popen([iahrl, "container", bringup, "learner",
                                    "--set", "/decision.train_steps=0", "--set", "/decision.checkpoint_every=0",
                                    "--set", "/decision.resume=false", "--set", "/decision.sac.precision=" + precision,
                                    "--set", "/decision.checkpoint=%s/replay.ckpt" % work,
                                    "--set", "/decision.policy_file=%s/replay.policy" % work],
                                   stdout=out, stderr=subprocess.STDOUT)
        t0 = time.monotonic()
        subprocess.call([iahrl, "bag", "play", bag, "--rate", str(rate), "--no-clock", "--delay", "2"],
                        stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        played = time.monotonic() - t0 - 2
        time.sleep(3)  # what it has queued
        learner.send_signal(signal.SIGINT)
        learner.wait()
    m = None
    for m in SAVED.finditer(open(log).read()):
        pass
    if not m:
        sys.exit("the learner wrote no checkpoint line: see " + log)
    return played, int(m.group(3)), int(m.group(1))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--task", default="three_way")
    p.add_argument("--method", default="iahrl", choices=["iahrl", "hctrl"])
    p.add_argument("--actors", default="1,2,4")
    p.add_argument("--short", type=int, default=10000)
    p.add_argument("--long", type=int, default=60000)
    p.add_argument("--rates", default="4,8,10,16,32")
    p.add_argument("--precisions", default="float64,float32")
    p.add_argument("--build", default="build")
    a = p.parse_args()
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    iahrl = os.path.abspath(os.path.join(a.build, "bin", "iahrl"))
    os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 30))
    os.environ["ROS_LOCALHOST_ONLY"] = "1"
    os.chdir(src)
    work = tempfile.mkdtemp(prefix="iahrl_distributed_")
    try:
        single = "bringup/train/%s_%s.yaml" % (a.task, a.method)
        dist = "bringup/train/%s_%s_distributed.yaml" % (a.task, a.method)
        configs = [("one container", single, [])] + [
            ("learner + %s actor%s" % (n, "s" if n != "1" else ""), dist, ["--set", "actor.replicas=" + n])
            for n in a.actors.split(",")]
        print("## Environment steps/s (%s, %s; %d - %d steps)\n" % (a.task, a.method, a.long, a.short))
        print("| graph | steps/s | ratio to one container | CPU s per 1000 steps | updates at %d steps | lost |" % a.long)
        print("|---|---:|---:|---:|---:|---:|")
        base = None
        for name, bringup, sets in configs:
            tag = re.sub(r"\W+", "_", name)
            w0, c0, m0 = train(iahrl, bringup, sets, a.short, work, tag + "_short")
            w1, c1, m = train(iahrl, bringup, sets, a.long, work, tag + "_long")
            steps = int(m.group(1)) - int(m0.group(1))  # as counted (the learner's may run over)
            rate = steps / (w1 - w0)
            base = base or rate
            print("| %s | %.0f | %.2f | %.2f | %s | %s |" % (name, rate, rate / base, (c1 - c0) / steps * 1000,
                                                          m.group(2), m.group(5) or "—"), flush=True)

        # one actor's transitions, recorded
        bag = os.path.join(work, "bag")
        run = subprocess.Popen([iahrl, "launch", dist, "--set", "actor.replicas=1",
                                "--set", "/decision.train_steps=40000",
                                "--set", "decision.checkpoint=%s/rec.ckpt" % work,
                                "--set", "decision.policy_file=%s/rec.policy" % work],
                               stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        time.sleep(0.5)
        rec = subprocess.Popen([iahrl, "bag", "record", bag, "/decision/transitions"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        run.wait()
        time.sleep(1)
        rec.send_signal(signal.SIGINT)
        rec.wait()
        info = subprocess.run([iahrl, "bag", "info", bag], capture_output=True, text=True).stdout
        count = int(re.search(r"Messages:\s+(\d+)", info).group(1))
        duration = float(re.search(r"Duration:\s+([\d.]+)s", info).group(1))
        per_actor = count / duration
        print("\n## The learner's capacity (one update per transition; %d transitions of one actor, "
              "%.1f/s as recorded)\n" % (count, per_actor))
        print("| precision | replay rate | transitions/s offered | actors it stands for | taken | lost | kept up |")
        print("|---|---:|---:|---:|---:|---:|---|")
        for precision in a.precisions.split(","):
            for rate in [float(r) for r in a.rates.split(",")]:
                played, taken, updates = replay(iahrl, bag, rate, precision, work, dist)
                # the learner counts the serial numbers before the first recorded one as lost too
                lost = count - taken
                print("| %s | %g | %.0f | %.1f | %d | %d | %s |" % (
                    precision, rate, count / played, count / played / per_actor, taken, lost,
                    "yes" if lost == 0 else "no"), flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
