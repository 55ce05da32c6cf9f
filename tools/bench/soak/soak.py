#!/usr/bin/python3
"""Soak: samples every container process of a long run every --every seconds (RSS, open file
descriptors, threads, the shared-memory files it maps) and says whether they stay flat after a
warm-up.

  tools/bench/soak/soak.py --launch BRINGUP [--set k=v]... [--duration S] [--out CSV]
      starts `iahrl launch BRINGUP` (loopback only, a domain of its own) and samples its
      containers until it ends or --duration passes (then stops it);
  tools/bench/soak/soak.py --attach REGEX [--duration S] [--out CSV]
      samples the running processes whose command line matches REGEX (e.g. the training runs
      of tools/experiment.py), picking up new ones as they start;
  tools/bench/soak/soak.py --report CSV [--warmup S] ...
      judges the samples of an earlier run again.

For a training graph, give the replay buffer a capacity it reaches within the warm-up (it grows
by design until full: `--set decision.sac.replay=2000` fills in ~60K steps), e.g.

  tools/bench/soak/soak.py --launch bringup/train/four_way_iahrl.yaml \
      --set decision.sac.replay=2000 --set decision.train_steps=100000000 --warmup 600

Every sample is a CSV row (t_s, pid, rss_kib, fds, threads, shm_maps); the machine's count of
/dev/shm entries is sampled too (pid 0). At the end, for every process sampled over at least
--min-span seconds after --warmup, the report gives the values of the first and the last fifth
of the span judged and the RSS slope (least squares, MiB per hour). A process is flat when the
median RSS of the last fifth of the judged span exceeds that of the first fifth by less than
--rss-tolerance (fraction), and the most descriptors, threads and mapped shared-memory files seen
in the last fifth are no more than in the first; the exit code is 1 when one is not.
"""
import argparse
import csv
import os
import re
import shlex
import signal
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def sample(pid):
    """(rss_kib, fds, threads, shm_maps) of `pid`, or None when it is gone."""
    try:
        with open(f'/proc/{pid}/status') as f:
            status = f.read()
        fds = len(os.listdir(f'/proc/{pid}/fd'))
        with open(f'/proc/{pid}/maps') as f:
            shm = {line.split(None, 5)[5].strip() for line in f
                   if '/dev/shm/' in line and len(line.split(None, 5)) == 6}
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    rss = int(re.search(r'^VmRSS:\s+(\d+)', status, re.M).group(1))
    threads = int(re.search(r'^Threads:\s+(\d+)', status, re.M).group(1))
    return rss, fds, threads, len(shm)


def matching(regex, exclude):
    found = []
    for d in os.listdir('/proc'):
        if not d.isdigit() or int(d) in exclude:
            continue
        try:
            with open(f'/proc/{d}/cmdline', 'rb') as f:
                cmd = f.read().replace(b'\0', b' ').decode(errors='replace')
        except (FileNotFoundError, ProcessLookupError, PermissionError):
            continue
        if regex.search(cmd):
            found.append(int(d))
    return found


def slope_per_hour(ts, ys):
    n = len(ts)
    mt, my = sum(ts) / n, sum(ys) / n
    den = sum((t - mt) ** 2 for t in ts)
    return 0.0 if den == 0 else sum((t - mt) * (y - my) for t, y in zip(ts, ys)) / den * 3600


def report(rows, a):
    by_pid = {}
    for t, pid, rss, fds, threads, shm in rows:
        if pid:
            by_pid.setdefault(pid, []).append((t, rss, fds, threads, shm))
    flat_all, judged = True, 0
    print('| pid | sampled s | RSS MiB (first → last fifth) | RSS MiB/h | fds | threads | shm files '
          '| flat |')
    print('|---:|---:|---:|---:|---:|---:|---:|:---:|')
    for pid, s in sorted(by_pid.items()):
        t0 = s[0][0]
        after = [x for x in s if x[0] - t0 >= a.warmup]
        if len(after) < 2 or after[-1][0] - after[0][0] < a.min_span:
            print(f'| {pid} | {s[-1][0] - t0:.0f} | too short after the warm-up | | | | | |')
            continue
        judged += 1
        # The first and the last fifth of the judged span: RSS by their medians, the counts by
        # their maxima (a thread that comes and goes is not growth; one more that stays is).
        k = max(1, len(after) // 5)
        first, last = after[:k], after[-k:]
        w = [statistics.median(x[1] for x in first)] + [max(x[i] for x in first) for i in (2, 3, 4)]
        e = [statistics.median(x[1] for x in last)] + [max(x[i] for x in last) for i in (2, 3, 4)]
        rss_growth = (e[0] - w[0]) / w[0]
        flat = rss_growth < a.rss_tolerance and all(e[i] <= w[i] for i in (1, 2, 3))
        flat_all &= flat
        mib_h = slope_per_hour([x[0] for x in after], [x[1] / 1024 for x in after])
        print(f'| {pid} | {after[-1][0] - t0:.0f} | {w[0] / 1024:.1f} → {e[0] / 1024:.1f} '
              f'| {mib_h:+.2f} | {w[1]} → {e[1]} | {w[2]} → {e[2]} | {w[3]} → {e[3]} '
              f'| {"yes" if flat else "NO"} |')
    shm = [r[5] for r in rows if r[1] == 0]
    if shm:
        print(f'\n/dev/shm entries on the machine: {shm[0]} at the start, {shm[-1]} at the end, '
              f'{max(shm)} at most')
    if judged == 0:
        print('no process was sampled long enough to judge')
        return False
    return flat_all


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument('--launch', metavar='BRINGUP')
    g.add_argument('--attach', metavar='REGEX')
    g.add_argument('--report', metavar='CSV', help='judge the samples of an earlier run')
    p.add_argument('--set', action='append', default=[], metavar='K=V')
    p.add_argument('--duration', type=float, default=3600.0, help='seconds (default 3600)')
    p.add_argument('--every', type=float, default=10.0, help='seconds between samples (10)')
    p.add_argument('--warmup', type=float, default=300.0, help='seconds not judged (300)')
    p.add_argument('--min-span', type=float, default=600.0,
                   help='seconds a process must be sampled after its warm-up to be judged (600)')
    p.add_argument('--rss-tolerance', type=float, default=0.05,
                   help='RSS growth after the warm-up still flat, a fraction (0.05)')
    p.add_argument('--out', default='soak.csv')
    a = p.parse_args()

    if a.report:
        with open(a.report, newline='') as f:
            rows = [(float(r[0]), int(r[1])) + tuple(int(x) for x in r[2:])
                    for r in csv.reader(f) if r and r[0] != 't_s']
        sys.exit(0 if report(rows, a) else 1)

    launcher = None
    if a.launch:
        iahrl = os.path.join(REPO, 'build', 'bin', 'iahrl')
        cmd = [iahrl, 'launch', a.launch] + [x for s in a.set for x in ('--set', s)]
        env = dict(os.environ, ROS_LOCALHOST_ONLY='1',
                   ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', str(150 + os.getpid() % 30)))
        log = open(a.out + '.log', 'w')
        launcher = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True)
        print('launched:', ' '.join(shlex.quote(c) for c in cmd), flush=True)
        regex = re.compile(r'iahrl container ' + re.escape(a.launch))
    else:
        regex = re.compile(a.attach)

    rows, start, me = [], time.monotonic(), {os.getpid()}
    with open(a.out, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['t_s', 'pid', 'rss_kib', 'fds', 'threads', 'shm_maps'])
        while time.monotonic() - start < a.duration:
            t = round(time.monotonic() - start, 1)
            for pid in matching(regex, me):
                s = sample(pid)
                if s:
                    rows.append((t, pid) + s)
                    w.writerow((t, pid) + s)
            shm_entries = len(os.listdir('/dev/shm'))
            rows.append((t, 0, 0, 0, 0, shm_entries))
            w.writerow((t, 0, 0, 0, 0, shm_entries))
            f.flush()
            if launcher and launcher.poll() is not None:
                print(f'the launch ended (exit code {launcher.returncode})', flush=True)
                break
            time.sleep(a.every)
    if launcher and launcher.poll() is None:
        os.killpg(launcher.pid, signal.SIGINT)
        launcher.wait(timeout=60)
    ok = report(rows, a)
    sys.exit(0 if ok else 1)


if __name__ == '__main__':
    main()
