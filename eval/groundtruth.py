"""The ground-truth tool: retarget clip A's sit from its seat height onto clip B's and compare
with B's real sit at that height, over each clip's seated phase."""
import argparse
import json
import math
import os
import shutil

import numpy as np

from .common import METHODS, REPO, Skip, data_dir, run, tool
from .metrics import derive_seat_placement, parse_window
from .plots import plot_pelvis_vs_real
from .readers import Positions
from .report import write_groundtruth_report
from .scenarios import pose_text

def joint_angles(pos, which, side):
    """Hip flexion (angle between the torso, pelvis → spine3/neck, and the thigh reversed) and
    knee flexion (0 = straight) in degrees, per frame."""
    def r(n):
        return pos.role(which, n)
    hip, knee, ankle = r(f"{side}_hip"), r(f"{side}_knee"), r(f"{side}_ankle")
    top = r("neck") if "neck" in pos.role_to_joint else r("spine3")
    torso = top - r("pelvis")
    thigh, shank = knee - hip, ankle - knee

    def ang(a, b):
        c = np.sum(a * b, axis=1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
        return np.degrees(np.arccos(np.clip(c, -1, 1)))
    return 180.0 - ang(torso, thigh), ang(thigh, shank)


def seat_frame(points, origin_xz, yaw_deg, seat_h):
    """Points (n x 3, motion frame) into the seat's frame: x right, y above the seat top, z
    forward from the seat centre."""
    yaw = math.radians(yaw_deg)
    c, s = math.cos(yaw), math.sin(yaw)
    d = points - np.array([origin_xz[0], 0.0, origin_xz[1]])
    # inverse of R_y(yaw)
    x = c * d[:, 0] - s * d[:, 2]
    z = s * d[:, 0] + c * d[:, 2]
    return np.stack([x, d[:, 1] - seat_h, z], axis=1)


# The ground-truth gates (issue: natural posture), judged on "ours" and reported for every method.
GATES = {
    "hips": ("hip joints above the seat as the real sitter's on that seat", 0.02, "m"),
    "torso": ("torso pitch (pelvis → neck, from vertical) as the person's on their own seat", 5.0, "deg"),
    "head": ("head above the hips as the person's", 0.02, "m"),
    "ankles": ("ankle height above the floor as the person's while theirs are on it (p95)", 0.01, "m"),
    "inside": ("deepest avatar joint inside the target chair", 0.01, "m"),
}


def torso_pitch_deg(pos, which, mask, yaw):
    """Mean forward lean of pelvis → neck (or spine3) from vertical over `mask`, degrees, in the
    seat's frame (positive = leaning towards the seat's front)."""
    top = pos.role(which, "neck") if "neck" in pos.role_to_joint else pos.role(which, "spine3")
    v = seat_frame(top[mask], (0.0, 0.0), yaw, 0.0) - seat_frame(pos.role(which, "pelvis")[mask], (0.0, 0.0), yaw, 0.0)
    return float(np.degrees(np.arctan2(v[:, 2], v[:, 1])).mean())


def ankle_heights(pos, which):
    """frames x 2: left and right ankle heights above the floor."""
    return np.stack([pos.role(which, "left_ankle")[:, 1], pos.role(which, "right_ankle")[:, 1]], axis=1)


def ankle_error_p95(person_pos, avatar_pos, avatar_which, mask):
    """p95 over the seated frames of |avatar ankle height - person ankle height| where the
    person's ankle is on the floor (within 2 cm of its 5th-percentile height over the clip: a
    seated foot rolls a little on its heel)."""
    pf, af = ankle_heights(person_pos, "person"), ankle_heights(avatar_pos, avatar_which)
    on_floor = (pf <= np.percentile(pf, 5, axis=0, keepdims=True) + 0.02) & mask[:, None]
    return float(np.percentile(np.abs(af - pf)[on_floor], 95)) if on_floor.any() else float("nan")


def deepest_inside(points, mesh, work, tag, log):
    """Deepest penetration (m, >= 0) of points (n x 3) into the closed mesh (hoi-preprocess distance)."""
    csv = os.path.join(work, f"{tag}_points.csv")
    out = os.path.join(work, f"{tag}_distances.csv")
    np.savetxt(csv, points, delimiter=",", fmt="%.6f")
    run([tool("hoi-preprocess"), "distance", "--mesh", mesh, "--points", csv, "--out", out], log)
    d = np.loadtxt(out, skiprows=1, ndmin=1)
    return float(max(0.0, -d.min()))


def seated_measures(pos, which, mask, origin_xz, yaw, seat_h):
    m = {}
    for j in ("pelvis", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle"):
        m[j] = seat_frame(pos.role(which, j)[mask], origin_xz, yaw, seat_h).mean(axis=0)
    out = {
        "pelvis_above_seat_m": float(m["pelvis"][1]),
        "hips_above_seat_m": float(0.5 * (m["left_hip"][1] + m["right_hip"][1])),
    }
    for part in ("knee", "ankle"):
        p = 0.5 * (m[f"left_{part}"] + m[f"right_{part}"])
        out[f"{part}_above_seat_m"] = float(p[1])
        out[f"{part}_forward_of_seat_centre_m"] = float(p[2])
    hips, knees = [], []
    for side in ("left", "right"):
        h, k = joint_angles(pos, which, side)
        hips.append(h[mask].mean())
        knees.append(k[mask].mean())
    head = pos.role(which, "head")[mask, 1] - 0.5 * (pos.role(which, "left_hip")[mask, 1] + pos.role(which, "right_hip")[mask, 1])
    out["head_above_hips_m"] = float(head.mean())
    out["torso_pitch_deg"] = torso_pitch_deg(pos, which, mask, yaw)
    out["hip_flexion_deg"] = float(np.mean(hips))
    out["knee_flexion_deg"] = float(np.mean(knees))
    # Leg length (hip → knee → ankle at this clip's skeleton), to normalise positions.
    leg = (np.linalg.norm(pos.role(which, "left_knee") - pos.role(which, "left_hip"), axis=1) +
           np.linalg.norm(pos.role(which, "left_ankle") - pos.role(which, "left_knee"), axis=1))
    out["leg_length_m"] = float(leg.mean())
    return out


def groundtruth(args):
    """Retarget clip A (seated on a seat of height seat_a) onto a seat of height seat_b and
    compare with clip B's real sit on seat_b, over each clip's seated phase."""
    pre, ret = tool("hoi-preprocess"), tool("hoi-retarget")
    for c in (args.clip_a, args.clip_b):
        if not os.path.exists(c):
            raise Skip(f"ground truth: {c} absent")
    name = args.name
    out = os.path.join(args.out, name)
    if os.path.isdir(out):
        shutil.rmtree(out)
    work = os.path.join(out, "work")
    os.makedirs(work)
    log = os.path.join(out, "commands.log")
    common = ["--preset", "chair"] + (["--joint-map", args.joint_map] if args.joint_map else [])
    skel = {"a": ["--skeleton", args.skeleton_a] if args.skeleton_a else [],
            "b": ["--skeleton", args.skeleton_b] if args.skeleton_b else []}
    clips = {}
    for tag, clip, seat in (("a", args.clip_a, args.seat_a), ("b", args.clip_b, args.seat_b)):
        ident = os.path.join(work, f"{tag}_identity.csv")
        run([ret, "--motion", clip, "--positions", ident] + skel[tag] + common, log)
        pos = Positions(ident)
        window = getattr(args, f"frames_{tag}", "")
        x, z, yaw, est, mask = derive_seat_placement(pos, parse_window(window, len(pos.frames)) if window else None)
        if seat == "auto" and est < 0.05:
            raise ValueError(f"clip {tag.upper()} ({clip}): the lowest pelvis phase puts the seat at {est:.3f} m, "
                             f"i.e. on the floor (frames {int(np.argmax(mask))}..{int(np.argmax(mask)) + int(mask.sum())}); "
                             f"give --frames-{tag} START:END around the seated part, or --seat-{tag} in metres")
        clips[tag] = {"clip": clip, "pos": pos, "x": x, "z": z, "yaw": yaw, "seat_estimate_m": est,
                      "seat_m": est if seat == "auto" else float(seat), "mask": mask}
    a, b = clips["a"], clips["b"]
    # Chairs: template chairs with the two seat heights; A's placed under A's seated pelvis.
    src, tgt = os.path.join(work, "seat_a.obj"), os.path.join(work, "seat_b.obj")
    run([pre, "template", "chair", "--seat-height", f"{a['seat_m']:.4f}", "--out", src], log)
    run([pre, "template", "chair", "--seat-height", f"{b['seat_m']:.4f}", "--out", tgt], log)
    hoimap = os.path.join(work, "a_to_b.hoimap")
    run([pre, "build-map", "--source", src, "--target", tgt, "--floor", "--out", hoimap,
         "--report", os.path.join(work, "map_report.json")], log)
    sp = pose_text([a["x"], 0.0, a["z"], a["yaw"]])
    runs = {}
    for method in METHODS:
        tag = method.replace("-", "_")
        posf = os.path.join(work, f"{tag}_positions.csv")
        cmd = [ret, "--motion", args.clip_a, "--map", hoimap, "--source-pose", sp, "--target-pose", "0,0,0,0",
               "--baseline", method, "--positions", posf, "--metrics", os.path.join(work, f"{tag}_metrics.json")]
        run(cmd + skel["a"] + common, log)
        runs[method] = Positions(posf)
    # Measures in each seat's frame: the retargeted avatars are in the target chair's frame
    # already (origin below the seat centre, +Z its front); B's person is moved into B's seat
    # frame from its own derived placement.
    res = {"clip_a": os.path.relpath(args.clip_a, REPO), "clip_b": os.path.relpath(args.clip_b, REPO),
           "seat_a_m": a["seat_m"], "seat_b_m": b["seat_m"],
           "seat_a_estimate_m": a["seat_estimate_m"], "seat_b_estimate_m": b["seat_estimate_m"],
           "seated_frames_a": int(a["mask"].sum()), "seated_frames_b": int(b["mask"].sum())}
    res["real_b"] = seated_measures(b["pos"], "person", b["mask"], (b["x"], b["z"]), b["yaw"], b["seat_m"])
    res["real_a_on_seat_a"] = seated_measures(a["pos"], "person", a["mask"], (a["x"], a["z"]), a["yaw"], a["seat_m"])
    for method in METHODS:
        res[method] = seated_measures(runs[method], "avatar", a["mask"], (0.0, 0.0), 0.0, b["seat_m"])
    keys = ["pelvis_above_seat_m", "hips_above_seat_m", "knee_above_seat_m", "knee_forward_of_seat_centre_m",
            "ankle_above_seat_m", "ankle_forward_of_seat_centre_m", "head_above_hips_m", "torso_pitch_deg",
            "hip_flexion_deg", "knee_flexion_deg"]
    res["error_vs_real_b"] = {m: {k: res[m][k] - res["real_b"][k] for k in keys} for m in METHODS}
    # The gates: each method's error against its reference (the real sitter on the target seat for
    # the hips; the person on their own seat for the torso, head and ankles; the target chair for
    # the depth), and whether "ours" meets each bound.
    src_ref = res["real_a_on_seat_a"]
    gates = {}
    for method in METHODS:
        r, av = res[method], runs[method]
        which = "avatar"
        arr = av.avatar
        step = max(1, len(arr) // 600)
        gates[method] = {
            "hips": r["hips_above_seat_m"] - res["real_b"]["hips_above_seat_m"],
            "torso": r["torso_pitch_deg"] - src_ref["torso_pitch_deg"],
            "head": r["head_above_hips_m"] - src_ref["head_above_hips_m"],
            "ankles": ankle_error_p95(runs[method], av, which, a["mask"]),
            "inside": deepest_inside(arr[::step].reshape(-1, 3), tgt, work, f"{method}_inside", log),
        }
    res["gates"] = {"bounds": {k: v[1] for k, v in GATES.items()}, "errors": gates,
                    "passed": {k: bool(abs(gates["ours"][k]) <= GATES[k][1]) for k in GATES}}
    with open(os.path.join(out, "metrics.json"), "w") as fh:
        json.dump(res, fh, indent=2)
    plot_pelvis_vs_real(runs, a, b, out)
    write_groundtruth_report(res, keys, out, GATES)
    return res


def groundtruth_defaults(out_root):
    """The shipped ground-truth comparisons (real data; skipped when absent)."""
    d = os.path.join(data_dir(), "motions", "cmu_sit")
    out = []
    for name, a, b in (("groundtruth_75_17_to_143_18", "75_17_30fps.bvh", "143_18_30fps.bvh"),
                       ("groundtruth_143_18_to_75_17", "143_18_30fps.bvh", "75_17_30fps.bvh"),
                       ("groundtruth_75_17_to_75_20", "75_17_30fps.bvh", "75_20_30fps.bvh")):
        out.append(argparse.Namespace(clip_a=os.path.join(d, a), seat_a="auto", clip_b=os.path.join(d, b),
                                      seat_b="auto", joint_map="", skeleton_a="", skeleton_b="", frames_a="", frames_b="",
                                      name=name, gate="",
                                      out=out_root))
    return out
