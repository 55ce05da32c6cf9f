#!/usr/bin/env python3
"""Renders a recorded episode of the driving stack as a bird's-eye view (the paper's Figure 5).

    build/bin/iahrl launch bringup/five_way_iahrl.yaml --set metrics.episodes=3 --record /tmp/run
    tools/render_episode.py /tmp/run [--episode 0] [--out DIR] [--every 1] [--radius 45] [--no-gif]

Reads only the recording (any bag of the driving stack: `iahrl launch --record`, `iahrl bag
record` or `ros2 bag record`), through `iahrl bag echo --json`: the lanes of /sim/map, the ego
(/sim/ego) and every vehicle (/sim/objects) as oriented boxes, the ego's imagined behaviours
(/imagination/behaviors; the chosen one of /decision/behavior thick and green), the predicted
trajectories of the surrounding vehicles (/perception/predictions, orange dots), and for the
chosen behaviour the three most attended vehicles (the Decision's attention row of the chosen
behaviour) in magenta with their attention weights. Writes DIR/frame_NNNN.png for every
--every-th step, DIR/episode.gif (unless --no-gif) and DIR/frames.json (per frame: the step, the
boxes drawn, the chosen behaviour, the attended vehicles and their weights). DIR defaults to
<bag>_episode<N>. The ego's box is placed from its rear axle with the rear overhang taken as
(length - wheelbase) / 2 (the recording has no overhang).
"""
import argparse
import json
import math
import os
import subprocess
import sys

TOPICS = ["/sim/map", "/sim/task", "/sim/ego", "/sim/objects", "/sim/step", "/perception/predictions",
          "/imagination/behaviors", "/decision/behavior"]
# Exact fill colours (tests count boxes by colour).
EGO, VEHICLE, ATTENDED = "#1f4fff", "#505050", "#ff00ff"
ACTION_NAMES = {2: ["go", "yield"], 3: ["change lane", "keep fast", "keep slow"]}
REASONS = {1: "success", 2: "collision", 3: "timeout", 4: "off route"}


def read_bag(bag, iahrl):
    """Every message of TOPICS as (topic, msg), in log order."""
    proc = subprocess.Popen([iahrl, "bag", "echo", bag, "--json"] + TOPICS, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    out = []
    for line in proc.stdout:
        m = json.loads(line)
        if m.get("msg") is not None:
            out.append((m["topic"], m["msg"]))
    err = proc.stderr.read()
    # exit 1 only says some topic was missing; the ones needed are checked below
    if proc.wait() not in (0, 1) or not out:
        sys.exit("iahrl bag echo %s failed: %s" % (bag, err.strip()))
    return out


def episode_frames(messages, episode):
    """(map, task, {step: {topic: msg}}) of one episode."""
    lane_map, task, steps = None, None, {}
    for topic, m in messages:
        ep = m["stamp"]["episode"]
        if topic == "/sim/map":
            if lane_map is None or ep <= episode:
                lane_map = m
            continue
        if ep != episode:
            continue
        if topic == "/sim/task":
            task = m
            continue
        steps.setdefault(m["stamp"]["step"], {})[topic] = m
    return lane_map, task, steps


def offset_polyline(pts, d):
    """The polyline moved by d to its left."""
    out = []
    for i in range(len(pts)):
        a, b = pts[max(0, i - 1)], pts[min(len(pts) - 1, i + 1)]
        dx, dy = b[0] - a[0], b[1] - a[1]
        n = math.hypot(dx, dy) or 1.0
        out.append((pts[i][0] - d * dy / n, pts[i][1] + d * dx / n))
    return out


def box_corners(cx, cy, yaw, length, width):
    c, s = math.cos(yaw), math.sin(yaw)
    return [(cx + c * dl - s * dw, cy + s * dl + c * dw)
            for dl, dw in ((length / 2, width / 2), (-length / 2, width / 2), (-length / 2, -width / 2),
                           (length / 2, -width / 2))]


def ego_box(e):
    overhang = max(0.0, (e["length_m"] - e["wheelbase_m"]) / 2)
    off = e["length_m"] / 2 - overhang
    return (e["x_m"] + off * math.cos(e["yaw_rad"]), e["y_m"] + off * math.sin(e["yaw_rad"]), e["yaw_rad"],
            e["length_m"], e["width_m"])


def attended(decision, predictions, k=3):
    """The k most attended valid prediction slots of the chosen behaviour: [(slot, weight)]."""
    if not decision or not predictions:
        return []
    z, m = decision["chosen"], decision["vehicle_count"]
    row = decision["attention"][z * 16:z * 16 + m]
    slots = [(j, w) for j, w in enumerate(row)
             if j < predictions["count"] and predictions["objects"][j]["valid"] and w is not None]
    return sorted(slots, key=lambda t: -t[1])[:k]


def draw_frame(plt, lane_map, task, frame, step, radius, path):
    from matplotlib.patches import Polygon
    e = frame["/sim/ego"]
    cx, cy = e["x_m"], e["y_m"]
    fig = plt.figure(figsize=(8, 8), dpi=100)
    ax = fig.add_axes([0.02, 0.02, 0.96, 0.9])
    ax.set_facecolor("white")
    for lane in (lane_map or {}).get("lanes", []):
        pts = [(p["x"], p["y"]) for p in lane["centerline"]]
        if len(pts) < 2:
            continue
        w = lane["width_m"] / 2
        ring = offset_polyline(pts, w) + offset_polyline(pts, -w)[::-1]
        ax.add_patch(Polygon(ring, closed=True, facecolor="#e4e4e4" if lane["internal"] else "#d0d0d0",
                             edgecolor="#b0b0b0", linewidth=0.4, zorder=1))
    predictions = frame.get("/perception/predictions")
    decision = frame.get("/decision/behavior")
    top = attended(decision, predictions)
    top_ids = {predictions["objects"][j]["object_id"]: w for j, w in top} if top else {}
    # predicted trajectories of the surrounding vehicles
    if predictions:
        for j in range(min(predictions["count"], len(predictions["objects"]))):
            p = predictions["objects"][j]
            if not p["valid"]:
                continue
            n = p["point_count"]
            hot = p["object_id"] in top_ids
            ax.plot(p["x_m"][:n], p["y_m"][:n], linestyle=":", marker=".", markersize=4,
                    color=ATTENDED if hot else "#ff8c00", linewidth=1.6 if hot else 1.0, zorder=3)
    # the ego's imagined behaviours
    behaviours = frame.get("/imagination/behaviors")
    chosen = decision["chosen"] if decision else None
    names = ACTION_NAMES.get(behaviours["count"] if behaviours else 0, [])
    if behaviours:
        for i in range(behaviours["count"]):
            b = behaviours["items"][i]
            n = b["imagined_count"]
            best = i == chosen
            # over the ego's (translucent) box, under the vehicles'
            ax.plot(b["imagined_x_m"][:n], b["imagined_y_m"][:n], marker="o", markersize=3 if best else 2,
                    color="#00a000" if best else "#6f8fff", linewidth=3 if best else 1.2,
                    linestyle="-" if best else "--", zorder=4.7 if best else 4.6,
                    label=(names[i] if i < len(names) else "behaviour %d" % i) + (" (chosen)" if best else ""))
    boxes = []
    objects = frame.get("/sim/objects")
    if objects:
        for o in objects["objects"][:objects["count"]]:
            if math.hypot(o["x_m"] - cx, o["y_m"] - cy) > radius * 1.5:
                continue
            hot = o["id"] in top_ids
            ax.add_patch(Polygon(box_corners(o["x_m"], o["y_m"], o["yaw_rad"], o["length_m"], o["width_m"]),
                                 closed=True, facecolor=ATTENDED if hot else VEHICLE, edgecolor="none",
                                 zorder=5))
            boxes.append({"id": o["id"], "x": o["x_m"], "y": o["y_m"], "attended": hot,
                          "weight": top_ids.get(o["id"])})
            if hot:
                ax.text(o["x_m"], o["y_m"] + 3.2, "%.2f" % top_ids[o["id"]], color=ATTENDED, fontsize=9,
                        ha="center", va="bottom", zorder=6, fontweight="bold", clip_on=True)
    ex, ey, eyaw, el, ew = ego_box(e)
    ax.add_patch(Polygon(box_corners(ex, ey, eyaw, el, ew), closed=True, facecolor=EGO, edgecolor="none",
                         alpha=0.6, zorder=4.5))
    ax.set_xlim(cx - radius, cx + radius)
    ax.set_ylim(cy - radius, cy + radius)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    title = "%s  episode %d  step %d" % (task["task"] if task else "", e["stamp"]["episode"], step)
    if decision and names:
        title += "   chosen: %s  p = [%s]" % (names[chosen] if chosen < len(names) else chosen,
                                               ", ".join("%.2f" % p for p in decision["probabilities"][:len(names)]))
    result = frame.get("/sim/step")
    if result:
        title += "\nreturn %.1f" % result["episode_return"]
        if result["done"]:
            title += "  (%s)" % REASONS.get(result["reason"], "done")
    fig.suptitle(title, fontsize=10)
    if behaviours:
        ax.legend(loc="lower left", fontsize=8)
    fig.savefig(path)
    plt.close(fig)
    return boxes, chosen, [[predictions["objects"][j]["object_id"], w] for j, w in top]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("bag", help="the bag directory (or its .mcap file)")
    p.add_argument("--episode", type=int, default=None, help="the episode index (default: the first recorded)")
    p.add_argument("--out", help="the output directory (default: <bag>_episode<N>)")
    p.add_argument("--every", type=int, default=1, help="render every N-th step")
    p.add_argument("--radius", type=float, default=45.0, help="half the view's width, metres around the ego")
    p.add_argument("--no-gif", action="store_true", help="PNG frames only")
    p.add_argument("--iahrl", default=os.environ.get("IAHRL_BIN", os.path.join(here, "..", "build", "bin", "iahrl")),
                   help="the iahrl command (default: build/bin/iahrl, or $IAHRL_BIN)")
    a = p.parse_args()
    if a.every < 1:
        p.error("--every must be >= 1")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("render_episode.py needs matplotlib (Debian: python3-matplotlib; tools/quickstart.sh installs it)")
    messages = read_bag(a.bag, a.iahrl)
    episodes = sorted({m["stamp"]["episode"] for t, m in messages if t == "/sim/ego"})
    if not episodes:
        sys.exit("%s has no /sim/ego: not a recording of the driving stack" % a.bag)
    episode = episodes[0] if a.episode is None else a.episode
    if episode not in episodes:
        sys.exit("%s has no episode %d (it has %s)" % (a.bag, episode, ", ".join(map(str, episodes))))
    lane_map, task, steps = episode_frames(messages, episode)
    if lane_map is None:
        sys.exit("%s has no /sim/map: record it too (it is latched)" % a.bag)
    out = a.out or "%s_episode%d" % (a.bag.rstrip("/"), episode)
    os.makedirs(out, exist_ok=True)
    frames, pngs = [], []
    drawable = [k for k in sorted(steps) if "/sim/ego" in steps[k]]
    for i, k in enumerate(drawable[::a.every]):
        path = os.path.join(out, "frame_%04d.png" % i)
        boxes, chosen, top = draw_frame(plt, lane_map, task, steps[k], k, a.radius, path)
        pngs.append(path)
        frames.append({"frame": i, "step": k, "png": os.path.basename(path), "boxes": boxes, "chosen": chosen,
                       "attended": top})
    with open(os.path.join(out, "frames.json"), "w") as f:
        json.dump({"bag": a.bag, "episode": episode, "task": task["task"] if task else None,
                   "radius_m": a.radius, "frames": frames}, f, indent=1)
    if not a.no_gif and pngs:
        from PIL import Image
        images = [Image.open(pth).convert("P", palette=Image.ADAPTIVE) for pth in pngs]
        images[0].save(os.path.join(out, "episode.gif"), save_all=True, append_images=images[1:],
                       duration=int(100 * a.every), loop=0)
    print("%d frames of episode %d (steps %d..%d) in %s" % (len(frames), episode, drawable[0], drawable[-1], out))


if __name__ == "__main__":
    main()
