#!/usr/bin/env python3
"""tools/attention.py's comparison and tools/study.py's table, on hand-made inputs.

attention.compare: a vehicle beside the ego but driving away is the nearest; one farther away
whose predicted path crosses the ego's chosen behaviour is the space-time closest; the attention
row picks the slot it weights most, padding slots never count. study.report: the mean, the
spread over seeds and the paper's number per point, from kept run records.
"""
import json
import os
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "tools"))
import attention  # noqa: E402
import study  # noqa: E402
from checks import check, finish  # noqa: E402 (tests/tools/checks.py)


def track(points, valid=1, object_id=0):
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    pad = 32 - len(points)
    return {"object_id": object_id, "valid": valid, "point_count": len(points), "x_m": xs + [0.0] * pad,
            "y_m": ys + [0.0] * pad}


# the ego at the origin heading +x at 8 m/s: its chosen behaviour every 0.5 s
ego_pts = [(4.0 * k, 0.0) for k in range(6)]
behaviour = {"imagined_count": 6, "imagined_x_m": [p[0] for p in ego_pts] + [0.0] * 26,
             "imagined_y_m": [p[1] for p in ego_pts] + [0.0] * 26}
preds = {"count": 4, "objects": [
    track([(-3.0 - 4.0 * k, 3.0) for k in range(6)], object_id=11),         # beside, driving away
    track([(16.0, -20.0 + 4.0 * k) for k in range(6)], object_id=12),       # crossing at t = 2.5 s
    track([(40.0, 30.0)] * 6, object_id=13),                                 # standing far off
    track([(1.0, 1.0)] * 6, valid=0, object_id=14),                         # padding
]}
attn = [0.0] * 64
attn[16 + 0], attn[16 + 1], attn[16 + 2], attn[16 + 3] = 0.1, 0.5, 0.2, 0.9  # behaviour 1's row
decision = {"chosen": 1, "vehicle_count": 5, "attention": attn, "behavior": behaviour}
got = attention.compare(decision, preds, {"x_m": 0.0, "y_m": 0.0})
check("attended, space-time closest, nearest, valid = %s (want (1, 1, 0, 3))" % (got,), got == (1, 1, 0, 3))
decision["chosen"] = 0  # behaviour 0's row is all zeros: the first valid slot wins the tie
got = attention.compare(decision, preds, {"x_m": 0.0, "y_m": 0.0})
check("the other behaviour's row: %s" % (got,), got is not None and got[1:] == (1, 0, 3))
one = {"count": 2, "objects": [preds["objects"][0], preds["objects"][3]]}
check("one valid vehicle: no comparison", attention.compare(decision, one, {"x_m": 0.0, "y_m": 0.0}) is None)

with tempfile.TemporaryDirectory() as d:
    class A:
        results, steps, episodes = d, 1000, 4
    for value, srs in ((0.0, (0.5, 0.75)), (0.1, (0.25,))):
        variant = study.STUDIES["sigma_xy"]["variant"](value)
        runs = os.path.join(study.point_dir(d, "sigma_xy", variant), "runs")
        os.makedirs(runs)
        for seed, sr in enumerate(srs):
            eps = [{"episode": i, "return": 1.0, "steps": 10 + i, "success": i < sr * 4, "collision": i >= sr * 4}
                   for i in range(4)]
            rec = {"task": "five_way", "method": "iahrl", "seed": seed, "episodes": 4, "steps": 1000, "SR": sr,
                   "CR": 1 - sr, "AS": 11.5, "AR": 1.0, "per_episode": eps, "variant": variant}
            name = "five_way_iahrl_%s_s%d_1000.json" % (variant, seed)
            with open(os.path.join(runs, name), "w") as f:
                json.dump(rec, f)
    study.STUDIES["sigma_xy"]["methods"] = ["iahrl"]
    rows = study.report(A, "sigma_xy")
    by = {r["point"]: r for r in rows}
    check("one row per point with runs: %s" % sorted(by), sorted(by) == [0.0, 0.1])
    check("SR mean over seeds %.3f" % by[0.0]["SR"], abs(by[0.0]["SR"] - 0.625) < 1e-9 and by[0.0]["seeds"] == 2)
    check("SR spread over seeds %.4f" % by[0.0]["SR_std"], abs(by[0.0]["SR_std"] - 0.1767767) < 1e-6)
    check("the paper's IAHRL beside each point", by[0.0]["paper_SR"] == 0.97 and by[0.1]["paper_SR"] == 0.89)
    check("sigma_xy.csv and .md written",
          os.path.exists(os.path.join(d, "sigma_xy.csv")) and os.path.exists(os.path.join(d, "sigma_xy.md")))

finish()
