#!/usr/bin/env python3
"""Does the attention go where it should? The paper's second question, measured.

    tools/attention.py [--tasks three_way,four_way,five_way,roundabout] [--episodes 100]
                       [--policy-dir bringup/policies]

Per task: records --episodes evaluation episodes of the IAHRL graph (bringup/<task>_iahrl.yaml,
seeds 1000000..., the shipped policy unless --policy-dir names another directory of
<task>_iahrl.policy files) with `iahrl launch --record` (kept under
build/experiments/attention/<task>/bag and reused), then reads /sim/ego, /perception/predictions
and /decision/behavior back and, at every high-level decision with at least two valid
vehicles, compares three vehicles:
  - the most attended: the largest weight of the Decision's attention row of the chosen behaviour;
  - the space-time closest: the smallest min_k |zeta_ego(t_k) - zeta_j(t_k)| over the chosen
    behaviour's imagined points and the vehicle's predicted points at the same times (the
    vehicle whose predicted trajectory comes closest to the chosen behaviour: the paper's claim is
    that the agent attends to it);
  - the nearest now: the smallest |position_j - ego| (the naive rule).
It reports how often the most attended vehicle is the space-time closest one, against how often
the nearest vehicle is (and chance, 1 / valid vehicles), overall and at the decisions where the
two rules disagree, in results/attention.csv and .md, and draws one such decision per task
(tools/render_episode.py's picture) as results/attention_<task>.png.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import render_episode  # noqa: E402  (the picture of one frame)
import experiment  # noqa: E402  (launch_env: a DDS domain no other experiment holds, this host only)
READ = ["/sim/map", "/sim/task", "/sim/ego", "/sim/objects", "/sim/step", "/perception/predictions",
        "/imagination/behaviors", "/decision/behavior"]
PARSED = {"/sim/ego", "/perception/predictions", "/decision/behavior", "/sim/map", "/sim/task"}


def record(task, a):
    out = os.path.join(a.build, "experiments", "attention", task)
    bag = os.path.join(out, "bag")
    done = os.path.join(out, "recorded.json")
    want = {"task": task, "episodes": a.episodes, "policy": os.path.join(a.policy_dir, "%s_iahrl.policy" % task)}
    try:
        if json.load(open(done)) == want and os.path.isdir(bag):
            return bag
    except (OSError, ValueError):
        pass
    subprocess.call(["rm", "-rf", out])
    os.makedirs(out)
    sys.stderr.write("recording %d episodes of %s ...\n" % (a.episodes, task))
    with open(os.path.join(out, "launch.log"), "w") as log:
        rc = subprocess.call([os.path.join(a.build, "bin", "iahrl"), "launch", "bringup/%s_iahrl.yaml" % task,
                              "--set", "metrics.episodes=%d" % a.episodes, "--set", "decision.checkpoint=" + want["policy"],
                              "--set", "metrics.output_dir=" + os.path.join(out, "metrics"), "--record", bag],
                             stdout=log, stderr=subprocess.STDOUT,
                             env=dict(experiment.launch_env(), SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo")),
                             pass_fds=experiment.children_keep_lock())
    if rc != 0:
        sys.exit("recording %s failed (exit %d): see %s" % (task, rc, os.path.join(out, "launch.log")))
    json.dump(want, open(done, "w"))
    return bag


def compare(decision, predictions, ego):
    """The most attended, the space-time closest and the nearest valid vehicle slot of one
    decision, and how many valid vehicles it had; None with fewer than two."""
    zeta = decision["behavior"]
    n = zeta["imagined_count"]
    ego_pts = list(zip(zeta["imagined_x_m"][:n], zeta["imagined_y_m"][:n]))
    z, width = decision["chosen"], decision["vehicle_count"]
    row = decision["attention"][z * 16:z * 16 + width]
    valid = [j for j in range(min(predictions["count"], width)) if predictions["objects"][j]["valid"]]
    if len(valid) < 2 or not ego_pts:
        return None

    def closest_approach(j):
        o = predictions["objects"][j]
        pts = list(zip(o["x_m"][:o["point_count"]], o["y_m"][:o["point_count"]]))
        # the same times: both are sampled every 0.5 s from the current step
        return min(math.hypot(ex - vx, ey - vy) for (ex, ey), (vx, vy) in zip(ego_pts, pts))

    st_j = min(valid, key=closest_approach)
    near_j = min(valid, key=lambda j: math.hypot(predictions["objects"][j]["x_m"][0] - ego["x_m"],
                                                  predictions["objects"][j]["y_m"][0] - ego["y_m"]))
    att_j = max(valid, key=lambda j: row[j] if row[j] is not None else -1)
    return att_j, st_j, near_j, len(valid)


def analyse(task, bag, a):
    """Counts over the decisions of the recording, and one example decision's frame."""
    proc = subprocess.Popen([os.path.join(a.build, "bin", "iahrl"), "bag", "echo", bag, "--json"] + READ,
                            stdout=subprocess.PIPE, text=True)
    st = {"task": task, "decisions": 0, "att_is_st": 0, "near_is_st": 0, "att_is_near": 0, "chance": 0.0,
          "disagree": 0, "att_is_st_disagree": 0, "episodes": set()}
    cur = {}           # (episode, step) -> {topic: parsed msg}
    raw = {}           # (episode, step) -> {topic: raw line}, the current episode only
    last_hl = {}       # episode -> the last high-level step seen
    lane_map, tasks, example, example_open = None, {}, None, False
    for line in proc.stdout:
        head = line[:80]
        topic = head[len('{"topic":"'):head.index('"', len('{"topic":"'))]
        if topic not in PARSED:
            # the bag's order is the recorder's arrival order, not the steps': the example's
            # other topics may come after its decision
            if example is None or example_open:
                m = json.loads(line)["msg"]
                key = (m["stamp"]["episode"], m["stamp"]["step"])
                if example is None:
                    raw.setdefault(key, {})[topic] = m
                elif key == example[0]:
                    example[1].setdefault(topic, m)
                elif key[0] != example[0][0] or key[1] > example[0][1] + 2:
                    example_open = False
            continue
        m = json.loads(line)["msg"]
        if topic == "/sim/map":
            lane_map = lane_map or m
            continue
        if topic == "/sim/task":
            tasks[m["stamp"]["episode"]] = m
            continue
        key = (m["stamp"]["episode"], m["stamp"]["step"])
        cur.setdefault(key, {})[topic] = m
        frame = cur[key]
        if len(frame) < 3:
            continue
        del cur[key]
        for k in [k for k in cur if k[0] < key[0] or (k[0] == key[0] and k[1] < key[1] - 5)]:
            del cur[k]
        if example is None:
            for k in [k for k in raw if k[0] < key[0] or (k[0] == key[0] and k[1] < key[1] - 5)]:
                del raw[k]
        d, p, e = frame["/decision/behavior"], frame["/perception/predictions"], frame["/sim/ego"]
        ep = key[0]
        if last_hl.get(ep) == d["high_level_step"]:
            continue  # not a new decision
        last_hl[ep] = d["high_level_step"]
        cmp = compare(d, p, e)
        if cmp is None:
            continue
        att_j, st_j, near_j, n_valid = cmp
        st["decisions"] += 1
        st["episodes"].add(ep)
        st["att_is_st"] += att_j == st_j
        st["near_is_st"] += near_j == st_j
        st["att_is_near"] += att_j == near_j
        st["chance"] += 1.0 / n_valid
        if near_j != st_j:
            st["disagree"] += 1
            st["att_is_st_disagree"] += att_j == st_j
            if example is None and att_j == st_j and n_valid >= 3 and key in raw:
                frame_all = dict(raw[key], **frame)
                example = (key, frame_all, {"attended": p["objects"][att_j]["object_id"],
                                            "closest": p["objects"][st_j]["object_id"],
                                            "nearest": p["objects"][near_j]["object_id"]})
                example_open = True
                raw.clear()
    proc.wait()
    st["episodes"] = len(st["episodes"])
    if example:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        (ep, step), frame, ids = example
        path = os.path.join(a.results, "attention_%s.png" % task)
        render_episode.draw_frame(plt, lane_map, tasks.get(ep), frame, step, 45.0, path)
        st["example"] = "episode %d step %d: attended = space-time closest = vehicle %d, nearest = vehicle %d" % (
            ep, step, ids["attended"], ids["nearest"])
    return st


def write(rows, a):
    keys = ["task", "episodes", "decisions", "attended_is_closest", "nearest_is_closest", "attended_is_nearest",
            "chance", "disagree", "attended_is_closest_when_disagree", "example"]
    with open(os.path.join(a.results, "attention.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in rows:
            w.writerow([r[k] if not isinstance(r[k], float) else "%.4f" % r[k] for k in keys])
    with open(os.path.join(a.results, "attention.md"), "w") as f:
        f.write("At every high-level decision with >= 2 valid vehicles: how often the most attended vehicle "
                "(chosen behaviour's attention row) is the one whose predicted trajectory comes closest in "
                "space-time to the chosen behaviour, against the nearest vehicle (the naive rule) and chance; "
                "the last column only over the decisions where nearest and space-time closest differ.\n\n")
        f.write("| task | episodes | decisions | attended = closest | nearest = closest | attended = nearest | "
                "chance | rules disagree | attended = closest when they disagree |\n"
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n")
        for r in rows:
            f.write("| %s | %d | %d | %.2f | %.2f | %.2f | %.2f | %d | %.2f |\n" % (
                r["task"], r["episodes"], r["decisions"], r["attended_is_closest"], r["nearest_is_closest"],
                r["attended_is_nearest"], r["chance"], r["disagree"], r["attended_is_closest_when_disagree"]))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--tasks", default="three_way,four_way,five_way,roundabout")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--policy-dir", default="bringup/policies")
    p.add_argument("--results", default="results")
    p.add_argument("--build", default="build")
    a = p.parse_args()
    rows = []
    for task in a.tasks.split(","):
        bag = record(task, a)
        st = analyse(task, bag, a)
        n = max(1, st["decisions"])
        rows.append({"task": task, "episodes": st["episodes"], "decisions": st["decisions"],
                     "attended_is_closest": st["att_is_st"] / n, "nearest_is_closest": st["near_is_st"] / n,
                     "attended_is_nearest": st["att_is_near"] / n, "chance": st["chance"] / n,
                     "disagree": st["disagree"],
                     "attended_is_closest_when_disagree": st["att_is_st_disagree"] / max(1, st["disagree"]),
                     "example": st.get("example", "")})
        sys.stderr.write("%s: %s\n" % (task, rows[-1]))
    write(rows, a)
    print(open(os.path.join(a.results, "attention.md")).read())


if __name__ == "__main__":
    main()
