#!/usr/bin/env python3
"""tools/render_episode.py on a short recorded episode of the real driving stack.

Records one evaluation episode of the five-way IAHRL graph (`iahrl launch --record`, the
episode cut at 150 steps), checks `iahrl bag echo --json` decodes every recorded type, renders
every 5th step and checks each picture: not blank, and in every frame where the vehicles lie
well apart inside the view, as many vehicle boxes (grey or magenta) as the recording has there;
the chosen behaviour's three most attended vehicles are magenta, and the GIF has every frame.

usage: render_episode_test.py BUILD_DIR SOURCE_DIR
"""
import json
import math
import os
import subprocess
import sys
import tempfile
from checks import check, finish  # tests/tools/checks.py

build, src = sys.argv[1], sys.argv[2]
iahrl = os.path.join(build, "bin", "iahrl")
env = dict(os.environ, SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"), IAHRL_BIN=iahrl)


def components(mask):
    """Connected 4-neighbour components of a boolean image: their pixel counts."""
    h, w = len(mask), len(mask[0])
    seen = [[False] * w for _ in range(h)]
    sizes = []
    for y0 in range(h):
        for x0 in range(w):
            if not mask[y0][x0] or seen[y0][x0]:
                continue
            seen[y0][x0] = True
            stack, n = [(y0, x0)], 0
            while stack:
                y, x = stack.pop()
                n += 1
                for yy, xx in ((y + 1, x), (y - 1, x), (y, x + 1), (y, x - 1)):
                    if 0 <= yy < h and 0 <= xx < w and mask[yy][xx] and not seen[yy][xx]:
                        seen[yy][xx] = True
                        stack.append((yy, xx))
            sizes.append(n)
    return sizes


with tempfile.TemporaryDirectory() as work:
    bag = os.path.join(work, "bag")
    r = subprocess.run([iahrl, "launch", os.path.join(src, "bringup/five_way_iahrl.yaml"),
                        "--set", "metrics.episodes=1", "--set", "sim.max_steps=150",
                        "--set", "metrics.output_dir=" + os.path.join(work, "metrics"), "--record", bag],
                       cwd=src, env=env, capture_output=True, text=True, timeout=240)
    check("the recorded launch ran (exit %d)" % r.returncode, r.returncode == 0)
    if r.returncode != 0:
        print(r.stdout[-3000:], r.stderr[-3000:])
        sys.exit(1)
    again = subprocess.run([iahrl, "launch", os.path.join(src, "bringup/five_way_iahrl.yaml"), "--record", bag],
                           cwd=src, env=env, capture_output=True, text=True, timeout=60)
    check("--record refuses to overwrite a bag", again.returncode != 0 and "exists" in again.stderr)

    echo = subprocess.run([iahrl, "bag", "echo", bag, "--json"], env=env, capture_output=True, text=True,
                          timeout=120)
    lines = [json.loads(x) for x in echo.stdout.splitlines()]
    topics = {m["topic"] for m in lines}
    check("bag echo --json decoded all %d messages" % len(lines),
          echo.returncode == 0 and all(m["msg"] is not None for m in lines))
    for t in ("/sim/map", "/sim/ego", "/sim/objects", "/perception/predictions", "/imagination/behaviors",
              "/decision/behavior", "/sim/step"):
        check("the recording has " + t, t in topics)

    out = os.path.join(work, "frames")
    r = subprocess.run([sys.executable, os.path.join(src, "tools/render_episode.py"), bag, "--out", out,
                        "--every", "5", "--iahrl", iahrl], env=env, capture_output=True, text=True, timeout=300)
    check("render_episode.py ran: " + (r.stdout.strip() or r.stderr.strip()[-500:]), r.returncode == 0)
    if r.returncode != 0:
        sys.exit(1)
    meta = json.load(open(os.path.join(out, "frames.json")))
    frames = meta["frames"]
    check("%d frames rendered" % len(frames), len(frames) >= 25)

    import matplotlib.image as mpimg
    from PIL import Image
    gif = Image.open(os.path.join(out, "episode.gif"))
    check("the GIF has every frame (%d)" % getattr(gif, "n_frames", 1), getattr(gif, "n_frames", 1) == len(frames))

    def rgb(hexcolour):
        return tuple(int(hexcolour[i:i + 2], 16) for i in (1, 3, 5))

    vehicle, attended = rgb("#505050"), rgb("#ff00ff")
    counted = 0
    magenta_frames = 0
    for f in frames:
        img = (mpimg.imread(os.path.join(out, f["png"]))[:, :, :3] * 255 + 0.5).astype("uint8")
        flat = img.reshape(-1, 3)
        distinct = len({tuple(p) for p in flat[::97]})
        if distinct < 5 or img.std() < 10:
            check("frame %d is blank (%d colours, std %.1f)" % (f["frame"], distinct, img.std()), False)
            continue
        if any(b["attended"] for b in f["boxes"]):
            magenta_frames += 1
        # frames where every vehicle near the view lies well inside it and 8 m from any other box
        boxes = f["boxes"]
        radius = meta["radius_m"]
        if not boxes:
            continue
        step = f["step"]
        ego_msg = next((m["msg"] for m in lines if m["topic"] == "/sim/ego" and m["msg"]["stamp"]["step"] == step),
                       None)
        ex, ey = ego_msg["x_m"], ego_msg["y_m"]
        inside = [b for b in boxes if abs(b["x"] - ex) < radius - 4 and abs(b["y"] - ey) < radius - 4]
        border = [b for b in boxes if b not in inside and abs(b["x"] - ex) < radius + 4 and
                  abs(b["y"] - ey) < radius + 4]
        pts = [(b["x"], b["y"]) for b in inside] + [(ex, ey)]
        apart = all(math.hypot(p[0] - q[0], p[1] - q[1]) >= 8 for i, p in enumerate(pts) for q in pts[i + 1:])
        if border or not apart or len(inside) < 2:
            continue
        mask = [[tuple(px) in (vehicle, attended) for px in row] for row in img]
        boxes_seen = [n for n in components(mask) if n >= 40]
        want_magenta = sum(1 for b in inside if b["attended"])
        magenta = [n for n in components([[tuple(px) == attended for px in row] for row in img]) if n >= 40]
        check("frame %d (step %d): %d vehicle boxes drawn (%d magenta), %d expected (%d attended)" %
              (f["frame"], step, len(boxes_seen), len(magenta), len(inside), want_magenta),
              len(boxes_seen) == len(inside) and len(magenta) == want_magenta)
        counted += 1
    check("%d frames had well separated vehicles to count" % counted, counted >= 2)
    check("%d frames mark attended vehicles in magenta" % magenta_frames, magenta_frames >= 1)
    attended_ok = all(len(f["attended"]) <= 3 and all(0 <= w <= 1 for _, w in f["attended"]) for f in frames)
    check("at most three attended vehicles per frame, weights in [0, 1]", attended_ok)

finish()
