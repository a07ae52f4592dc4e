#!/usr/bin/python3
"""hoi evaluation driver (issue 6 "Evaluation"); run it through scripts/eval.sh.

  hoi_eval.py run SCENARIO.yaml [...]     one or more scenarios -> eval/<name>/
  hoi_eval.py all                         every eval/scenarios/*.yaml, then eval/index.md
  hoi_eval.py groundtruth --clip-a A.bvh --seat-a H --clip-b B.bvh --seat-b H [--name N]
                                          retarget A's sit from seat height H_a onto H_b and
                                          compare with B's real sit at H_b (seated phase)

Everything measured here is computed by hoi-preprocess / hoi-retarget on this run (metrics
JSON, per-frame CSV, joint positions) or by the code below from those files; nothing is
hard-coded. Python 3 with Debian's python3-numpy, python3-yaml and python3-matplotlib only.

Scenario YAML (eval/scenarios/*.yaml; every key documented in README "Evaluation"):
  name, title, description   identify the scenario; description goes into the report
  kind                       chair | glass (floor mode, seat-height plots / full ball)
  source, target             {template: chair|glass, params: {seat_height: 0.45, ...}}
                             (params are hoi-preprocess template options, '_' for '-')
  pair_spec                  instead of templates: a hoi-preprocess pair spec (raw meshes +
                             landmarks), run with --allow-folds (folds are reported)
  motion                     {procedural: sit, params: {...}} | {procedural: grasp,
                             params: {...}} | {file: PATH, skeleton: ASF, scale: S,
                             joint_map: cmu}; PATH (and ASF, for an AMC clip) may start
                             with $HOI_DATA (default ../shared/data)
  source_pose                [x, y, z, yaw_deg] or "seat-under-pelvis" (derived, see
                             derive_seat_placement)
  seat_window                [START, END): frames in which the seated phase is looked for
                             (placement, seated metrics, key frames); default the whole clip
  floor_height               "auto" or metres: the motion frame's floor height (the source
                             object stands on it); default 0. auto: the 5th percentile of
                             each frame's lowest joint
  source_seat_centre_z       pair_spec with seat-under-pelvis: the seat centre's z in the
                             source object frame (m, before scaling); default 0
  scale_source_to_seat       pair_spec with seat-under-pelvis: true scales the source mesh
                             (its units) so that its seat top (source_seat_height) comes to
                             the derived seat height
  target_pose                [x, y, z, yaw_deg] or "same" (default)
  preset, contact_distance   hoi-retarget options
  requires_data              true: skipped cleanly when $HOI_DATA is absent
  expect                     free text: what the scenario is meant to show (not a result)
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import yaml

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
METHODS = ["copy", "no-ik", "ours"]
METHOD_LABEL = {"copy": "copy (unretargeted)", "no-ik": "mapped joints, no IK", "ours": "ours (map + IK)"}
METHOD_COLOR = {"copy": "tab:gray", "no-ik": "tab:orange", "ours": "tab:blue"}
# Height of the hip joints above the seat top when seated. The same constant the procedural
# sit-down uses (core/assets/sit_motion.h, hip_above_seat_m), so a real clip's seat is placed
# exactly where the procedural motion would put it.
HIP_ABOVE_SEAT_M = 0.09
# Hip joints rest this far behind the seat centre (sit_motion.h seat_z_m = -0.02).
HIP_BEHIND_SEAT_CENTRE_M = 0.02


class Skip(Exception):
    """A scenario that cannot run here (e.g. the real data is absent)."""


def data_dir():
    return os.environ.get("HOI_DATA", os.path.join(REPO, "..", "shared", "data"))


def bin_dir():
    return os.environ.get("HOI_BIN", os.path.join(REPO, "build", "release"))


def tool(name):
    sub = {"hoi-preprocess": "preprocess", "hoi-retarget": "clients/hoi_retarget"}[name]
    path = os.path.join(bin_dir(), sub, name)
    if not os.path.exists(path):
        raise SystemExit(f"hoi_eval: {path} not found; build it (scripts/eval.sh builds it) or set HOI_BIN")
    return path


def run(cmd, log, ok_codes=(0,)):
    """Runs a command, appends its command line and output to `log`; returns (code, stdout)."""
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + f"\n# exit {p.returncode}, {time.monotonic() - t0:.2f} s\n")
        f.write(p.stdout + p.stderr + "\n")
    if p.returncode not in ok_codes:
        raise RuntimeError(f"{os.path.basename(cmd[0])} failed (exit {p.returncode}): {p.stderr.strip()[-800:]}")
    return p.returncode, p.stdout


def expand(path, base):
    path = path.replace("$HOI_DATA", data_dir())
    return path if os.path.isabs(path) else os.path.normpath(os.path.join(base, path))


# ---------------------------------------------------------------- files written by hoi tools


def read_obj(path):
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("v "):
                v.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                f.append([int(x.split("/")[0]) - 1 for x in line.split()[1:4]])
    return np.array(v), np.array(f, dtype=int)


def read_frames_csv(path):
    cols = None
    rows = []
    with open(path) as fh:
        for line in fh:
            parts = line.strip().split(",")
            if cols is None:
                cols = parts
                continue
            rows.append([float(x) for x in parts])
    arr = np.array(rows) if rows else np.zeros((0, len(cols)))
    return {c: arr[:, i] for i, c in enumerate(cols)}


class Positions:
    """Joint positions from hoi-retarget --positions: person (source object frame) and avatar
    (target object frame), shape frames x joints x 3; skeleton names, parents and roles."""

    def __init__(self, path):
        frames, names, parents, roles, p, a = [], {}, {}, {}, {}, {}
        with open(path) as fh:
            next(fh)
            for line in fh:
                fr, j, name, parent, role, *xyz = line.rstrip("\n").split(",")
                fr, j = int(fr), int(j)
                names[j], parents[j], roles[j] = name, int(parent), role
                p[(fr, j)] = [float(x) for x in xyz[0:3]]
                a[(fr, j)] = [float(x) for x in xyz[3:6]]
                if not frames or frames[-1] != fr:
                    frames.append(fr)
        nj = len(names)
        self.frames = np.array(frames)
        self.names = [names[j] for j in range(nj)]
        self.parents = [parents[j] for j in range(nj)]
        self.role_to_joint = {roles[j]: j for j in range(nj) if roles[j]}
        self.person = np.array([[p[(f, j)] for j in range(nj)] for f in frames])
        self.avatar = np.array([[a[(f, j)] for j in range(nj)] for f in frames])

    def role(self, which, name):
        """frames x 3 positions of a role joint ("pelvis", "left_knee", ...)."""
        arr = self.person if which == "person" else self.avatar
        return arr[:, self.role_to_joint[name], :]


# ------------------------------------------------------------------ seated phase and placement


def seated_phase(pelvis_y, tolerance_m=0.03, skip=1):
    """Frames of the longest run in which the pelvis is within `tolerance_m` of its lowest
    height (frame 0 skipped: CMU's cgspeed files start with a T-pose). A clip may sit more
    than once (143_18); the longest run is taken. Returns a boolean mask."""
    y = np.asarray(pelvis_y, dtype=float)
    mask = np.zeros(len(y), dtype=bool)
    if len(y) <= skip:
        return mask
    low = y[skip:].min()
    near = np.zeros(len(y), dtype=bool)
    near[skip:] = y[skip:] <= low + tolerance_m
    best, start = (0, 0), None
    for i in range(len(y) + 1):
        if i < len(y) and near[i]:
            start = i if start is None else start
        elif start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    mask[best[0]:best[1]] = True
    return mask


def parse_window(text, n):
    """'START:END' (frame indices, END exclusive, either may be empty) -> boolean mask."""
    mask = np.ones(n, dtype=bool)
    if text:
        a, _, b = text.partition(":")
        mask[:] = False
        mask[int(a) if a else 0:int(b) if b else n] = True
    return mask


def floor_height_auto(pos):
    """The motion frame's floor: the 5th percentile over frames of the lowest joint's height
    (a percentile, not the minimum, so that a toe that dips below the floor in one frame does
    not set it; frames spent climbing are above it and do not lower it)."""
    return float(np.percentile(pos.person[:, :, 1].min(axis=1), 5))


def derive_seat_placement(pos, window=None, floor_y=0.0, seat_centre_z=0.0):
    """Where to put a template chair under a real sitter, from the identity pass's person
    joints (motion frame, metres): over the seated phase (seated_phase on the pelvis), the mean
    of the two hip joints gives the seat: its top HIP_ABOVE_SEAT_M below them, its centre
    HIP_BEHIND_SEAT_CENTRE_M in front of them; the chair's front (+Z) faces the way the
    pelvis faces (left hip minus right hip, crossed with +Y). `window` (a boolean mask over
    frames, or None) limits where the seated phase is looked for; `floor_y` is the motion
    frame's floor (the seat height is measured from it); `seat_centre_z` is where the seat
    centre lies in front of the object's origin (0 for the template chair), so the origin is
    put that far behind the seat centre. Returns (x, z, yaw_deg, seat_height_m, mask)."""
    y = pos.role("person", "pelvis")[:, 1]
    if window is None:
        mask = seated_phase(y)
    else:
        # Frames outside the window are made "high" so that they never count as seated.
        masked = np.where(window, y, np.inf)
        mask = seated_phase(masked) & window
    if not mask.any():
        raise ValueError("no seated phase found (give a frame window that contains the sit)")
    hips = 0.5 * (pos.role("person", "left_hip") + pos.role("person", "right_hip"))[mask]
    lr = (pos.role("person", "left_hip") - pos.role("person", "right_hip"))[mask].mean(axis=0)
    fwd = np.cross(lr, [0.0, 1.0, 0.0])
    fwd[1] = 0.0
    fwd /= np.linalg.norm(fwd)
    centre = hips.mean(axis=0)
    origin = centre + (HIP_BEHIND_SEAT_CENTRE_M - seat_centre_z) * fwd
    yaw = math.degrees(math.atan2(fwd[0], fwd[2]))
    return float(origin[0]), float(origin[2]), yaw, float(centre[1] - HIP_ABOVE_SEAT_M - floor_y), mask


# ----------------------------------------------------------------------------- the pipeline


def template_args(spec):
    kind = spec["template"]
    if kind not in ("chair", "glass"):
        raise ValueError(f"unknown template '{kind}' (chair or glass)")
    args = [kind]
    for k, v in (spec.get("params") or {}).items():
        if isinstance(v, bool):
            if v:
                args.append("--" + k.replace("_", "-"))
        else:
            args += ["--" + k.replace("_", "-"), str(v)]
    return args


def seat_height(spec):
    if spec is None or spec.get("template") != "chair":
        return None
    return float((spec.get("params") or {}).get("seat_height", 0.45))


def pose_text(p):
    return ",".join(f"{float(x):.6f}" for x in p)


def scaled_pair_spec(path, scale, work):
    """A copy of a pair spec in `work` with the source mesh scaled by `scale` (its units
    multiplied; placement translations too) and mesh paths made absolute, so that a raw source
    seat can be brought to the height the clip's seated pelvis implies."""
    with open(path) as fh:
        spec = yaml.safe_load(fh)
    base = os.path.dirname(os.path.abspath(path))
    for side in ("source", "target"):
        spec[side]["mesh"] = os.path.normpath(os.path.join(base, spec[side]["mesh"]))
    src = spec["source"]
    if src.get("units", "auto") == "auto":
        raise ValueError("scale_source_to_seat needs the source's units in the pair spec (not auto)")
    src["units"] = float(src["units"]) * scale
    pl = src.get("placement")
    if isinstance(pl, dict) and "translation" in pl:
        pl["translation"] = [float(t) * scale for t in pl["translation"]]
    for lm in spec.get("landmarks") or []:
        lm["source"] = [float(t) * scale for t in lm["source"]]
    out = os.path.join(work, "pair_spec_scaled.yaml")
    with open(out, "w") as fh:
        yaml.safe_dump(spec, fh, sort_keys=False)
    return out


def run_scenario(path, out_root):
    with open(path) as fh:
        sc = yaml.safe_load(fh)
    base = os.path.dirname(os.path.abspath(path))
    name = sc["name"]
    if sc.get("requires_data") and not os.path.isdir(data_dir()):
        raise Skip(f"{name}: {data_dir()} absent (real-data scenario)")
    out = os.path.join(out_root, name)
    if os.path.isdir(out):
        shutil.rmtree(out)
    work = os.path.join(out, "work")
    os.makedirs(work)
    log = os.path.join(out, "commands.log")
    pre, ret = tool("hoi-preprocess"), tool("hoi-retarget")
    kind = sc.get("kind", "chair")
    floor = kind != "glass"
    info = {"scenario": name, "title": sc.get("title", name), "kind": kind}

    # Motion.
    m = sc["motion"]
    retarget_args = []
    if "procedural" in m:
        params = m.get("params") or {}
        motion = os.path.join(work, "motion.bvh")
        if m["procedural"] == "sit":
            cmd = [pre, "template", "sit-motion", "--out", motion]
        elif m["procedural"] == "grasp":
            cmd = [pre, "template", "grasp-motion", "--out", motion]
            retarget_args += ["--joint-map", "mano"]
        else:
            raise ValueError(f"unknown procedural motion '{m['procedural']}' (sit or grasp)")
        for k, v in params.items():
            cmd += ["--" + k.replace("_", "-"), str(v)]
        run(cmd, log)
        retarget_args += ["--scale", "0.01"]
        info["motion"] = f"procedural {m['procedural']} {params}"
    else:
        motion = expand(m["file"], base)
        if not os.path.exists(motion):
            raise Skip(f"{name}: motion {motion} absent")
        if m.get("skeleton"):
            skel = expand(m["skeleton"], base)
            if not os.path.exists(skel):
                raise Skip(f"{name}: skeleton {skel} absent")
            retarget_args += ["--skeleton", skel]
        if m.get("scale"):
            retarget_args += ["--scale", str(m["scale"])]
        if m.get("joint_map"):
            retarget_args += ["--joint-map", str(m["joint_map"])]
        info["motion"] = os.path.relpath(motion, REPO)
    retarget_args += ["--preset", sc.get("preset", "chair")]
    if sc.get("contact_distance") is not None:
        retarget_args += ["--contact-distance", str(sc["contact_distance"])]

    # Source placement (before the objects: a derived placement also fixes the seat height).
    src_spec = sc.get("source")
    sp = sc.get("source_pose", [0, 0, 0, 0])
    window = None
    pair_spec_path = expand(sc["pair_spec"], base) if "pair_spec" in sc else None
    if sp == "seat-under-pelvis" or sc.get("floor_height") == "auto" or sc.get("seat_window"):
        ident = os.path.join(work, "identity_positions.csv")
        run([ret, "--motion", motion, "--positions", ident] + retarget_args, log)
        ident_pos = Positions(ident)
        if sc.get("seat_window"):
            a, b = sc["seat_window"]
            window = parse_window(f"{a}:{b}", len(ident_pos.frames))
            info["seat_window"] = [int(a), int(b)]
    floor_y = sc.get("floor_height", 0.0)
    if floor_y == "auto":
        floor_y = floor_height_auto(ident_pos)
        info["floor_height_m"] = floor_y
    floor_y = float(floor_y)
    if sp == "seat-under-pelvis":
        scale = 1.0
        seat_z = float(sc.get("source_seat_centre_z", 0.0))
        # For a raw source mesh scaled to the derived seat, the seat centre moves with the scale;
        # the derived height does not depend on it, so it is found first with the unscaled offset.
        _, _, _, seat, _ = derive_seat_placement(ident_pos, window, floor_y, seat_z)
        if pair_spec_path and sc.get("scale_source_to_seat"):
            scale = seat / float(sc["source_seat_height"])
        x, z, yaw, seat, _ = derive_seat_placement(ident_pos, window, floor_y, seat_z * scale)
        sp = [x, floor_y, z, yaw]
        info["derived_placement"] = {"x_m": x, "z_m": z, "yaw_deg": yaw, "seat_height_m": seat,
                                     "floor_height_m": floor_y}
        if pair_spec_path:
            info["derived_placement"]["source_scale"] = scale
            info["derived_placement"]["seat_centre_z_m"] = seat_z * scale
            if scale != 1.0:
                pair_spec_path = scaled_pair_spec(pair_spec_path, scale, work)
                sc = dict(sc)
                sc["source_seat_height"] = float(sc["source_seat_height"]) * scale
        else:
            src_spec = dict(src_spec)
            src_spec["params"] = dict(src_spec.get("params") or {})
            src_spec["params"]["seat_height"] = round(seat, 4)
    elif floor_y != 0.0:
        sp = [sp[0], floor_y, sp[2], sp[3]]
    tp = sc.get("target_pose", "same")
    tp = sp if tp == "same" else tp
    info["source_pose"], info["target_pose"] = sp, tp

    # Objects and map.
    t0 = time.monotonic()
    hoimap = os.path.join(work, "pair.hoimap")
    report = os.path.join(work, "map_report.json")
    if pair_spec_path:
        spec = pair_spec_path
        keep = os.path.join(work, "intermediate")
        run([pre, "pair", "--spec", spec, "--out", hoimap, "--report", report, "--progress=none",
             "--keep-intermediate", keep, "--allow-folds"], log)
        src_mesh, tgt_mesh = os.path.join(keep, "I1.obj"), os.path.join(keep, "I2.obj")
        with open(report) as fh:
            rep = json.load(fh)
        info["map"] = dict(rep.get("map", {}))
        info["map"]["fold_free"] = rep.get("fold_free")
        info["pair_report"] = {k: rep.get(k) for k in ("timings", "unfixable_inverted_tets", "correspond")}
    else:
        src_mesh, tgt_mesh = os.path.join(work, "source.obj"), os.path.join(work, "target.obj")
        run([pre, "template"] + template_args(src_spec) + ["--out", src_mesh], log)
        run([pre, "template"] + template_args(sc["target"]) + ["--out", tgt_mesh], log)
        cmd = [pre, "build-map", "--source", src_mesh, "--target", tgt_mesh, "--out", hoimap, "--report", report]
        if floor:
            cmd.append("--floor")
        run(cmd, log)
        with open(report) as fh:
            info["map"] = json.load(fh)
    info["offline_s"] = time.monotonic() - t0
    info["source_seat_m"] = sc.get("source_seat_height", seat_height(src_spec))
    info["target_seat_m"] = sc.get("target_seat_height", seat_height(sc.get("target")))

    # The three methods.
    results = {}
    variants = {v["name"]: v for v in sc.get("variants") or []}
    for v in variants.values():
        METHOD_LABEL.setdefault(v["name"], v.get("label", v["name"]))
        METHOD_COLOR.setdefault(v["name"], v.get("color", "tab:green"))
    for method in METHODS + list(variants):
        tag = method.replace("-", "_")
        extra = [str(a) for a in variants[method].get("args", [])] if method in variants else []
        cmd = [ret, "--motion", motion, "--map", hoimap, "--source-pose", pose_text(sp), "--target-pose",
               pose_text(tp), "--baseline", "ours" if method in variants else method] + extra + [
               "--metrics", os.path.join(work, f"{tag}_metrics.json"),
               "--frames", os.path.join(work, f"{tag}_frames.csv"),
               "--positions", os.path.join(work, f"{tag}_positions.csv")] + retarget_args
        if method != "no-ik":
            cmd += ["--out", os.path.join(out, f"{tag}.bvh")]
        run(cmd, log)
        with open(os.path.join(work, f"{tag}_metrics.json")) as fh:
            metrics = json.load(fh)
        results[method] = {"metrics": metrics, "frames": read_frames_csv(os.path.join(work, f"{tag}_frames.csv")),
                           "positions": Positions(os.path.join(work, f"{tag}_positions.csv"))}
    src_v, src_f = read_obj(src_mesh)
    tgt_v, tgt_f = read_obj(tgt_mesh)
    derived = derive_metrics(results, info, window, ((src_v, src_f), (tgt_v, tgt_f)) if kind == "chair" else None)
    info["derived"] = derived
    plots = make_plots(results, info, out)
    keys = render_key_frames(results, info, (src_v, src_f), (tgt_v, tgt_f), out, sc.get("key_frames"), sc.get("view"),
                             window)
    summary = {**info, "methods": {k: v["metrics"] for k, v in results.items()}}
    with open(os.path.join(out, "metrics.json"), "w") as fh:
        json.dump(summary, fh, indent=2, default=float)
    write_report(sc, summary, plots, keys, out)
    return summary


def windowed_seated_phase(pelvis_y, window):
    """seated_phase, looked for only inside `window` (boolean mask or None)."""
    if window is None:
        return seated_phase(pelvis_y)
    return seated_phase(np.where(window, pelvis_y, np.inf)) & window


def surface_below(mesh, points):
    """For each point (n x 3, +Y up), the height of the highest surface of `mesh` ((V, F):
    V #V x 3 positions, F #F x 3 indices) straight below it, or NaN when nothing is below:
    the seat a seated pelvis rests on, measured on the surface the map actually uses (I1,
    I2) rather than on a documented seat height."""
    v, f = mesh
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    out = np.full(len(points), np.nan)
    for i, p in enumerate(points):
        # Barycentric coordinates of p's ground projection in each triangle's xz projection.
        d0, d1, dp = b[:, [0, 2]] - a[:, [0, 2]], c[:, [0, 2]] - a[:, [0, 2]], p[[0, 2]] - a[:, [0, 2]]
        den = d0[:, 0] * d1[:, 1] - d0[:, 1] * d1[:, 0]
        ok = np.abs(den) > 1e-14
        den = np.where(ok, den, 1.0)
        u = (dp[:, 0] * d1[:, 1] - dp[:, 1] * d1[:, 0]) / den
        w = (d0[:, 0] * dp[:, 1] - d0[:, 1] * dp[:, 0]) / den
        inside = ok & (u >= 0) & (w >= 0) & (u + w <= 1)
        y = a[:, 1] + u * (b[:, 1] - a[:, 1]) + w * (c[:, 1] - a[:, 1])
        y = y[inside & (y <= p[1])]
        if len(y):
            out[i] = y.max()
    return out


def derive_metrics(results, info, window=None, meshes=None):
    """Seated-phase figures from the per-frame CSVs (phase detected on the person's pelvis,
    inside `window` when given). `meshes` = (I1, I2) as (V, F) adds the height of the surface
    below the seated hip joints, person on I1 and each method's avatar on I2."""
    d = {}
    fr = results["ours"]["frames"]
    if len(fr["frame"]) == 0:
        return d
    mask = windowed_seated_phase(fr["pelvis_y_person_m"], window)
    d["seated_frames"] = int(mask.sum())
    d["seated_first_frame"] = int(np.argmax(mask)) if mask.any() else -1
    pos = results["ours"]["positions"]
    hip_roles = "left_hip" in pos.role_to_joint and "right_hip" in pos.role_to_joint
    for method, r in results.items():
        f = r["frames"]
        e = {}
        if mask.any():
            e["pelvis_y_seated_m"] = float(np.mean(f["pelvis_y_avatar_m"][mask]))
            ce = f["contact_error_cm"][mask]
            ce = ce[~np.isnan(ce)]
            e["contact_error_seated_cm"] = float(ce.mean()) if len(ce) else None
            if hip_roles and info.get("target_seat_m") is not None:
                p = r["positions"]
                hips = 0.5 * (p.role("avatar", "left_hip") + p.role("avatar", "right_hip"))[mask]
                e["hips_above_target_seat_m"] = float(hips[:, 1].mean() - info["target_seat_m"])
            if hip_roles and meshes is not None:
                p = r["positions"]
                hips = 0.5 * (p.role("avatar", "left_hip") + p.role("avatar", "right_hip"))[mask]
                below = surface_below(meshes[1], hips)
                e["hips_above_i2_below_m"] = float(np.nanmean(hips[:, 1] - below)) if np.isfinite(below).any() else None
                e["i2_below_hips_m"] = float(np.nanmean(below)) if np.isfinite(below).any() else None
            if "left_knee" in pos.role_to_joint:
                p = r["positions"]
                e["knee_separation_seated_m"] = float(np.linalg.norm(
                    p.role("avatar", "left_knee") - p.role("avatar", "right_knee"), axis=1)[mask].mean())
        d[method] = e
    if mask.any() and "left_knee" in pos.role_to_joint:
        d["person_knee_separation_seated_m"] = float(np.linalg.norm(
            pos.role("person", "left_knee") - pos.role("person", "right_knee"), axis=1)[mask].mean())
    if mask.any() and hip_roles and meshes is not None:
        p = results["ours"]["positions"]
        hips = 0.5 * (p.role("person", "left_hip") + p.role("person", "right_hip"))[mask]
        below = surface_below(meshes[0], hips)
        if np.isfinite(below).any():
            d["person_hips_above_i1_below_m"] = float(np.nanmean(hips[:, 1] - below))
            d["i1_below_person_hips_m"] = float(np.nanmean(below))
    if mask.any() and hip_roles and info.get("source_seat_m") is not None:
        p = results["ours"]["positions"]
        hips = 0.5 * (p.role("person", "left_hip") + p.role("person", "right_hip"))[mask]
        d["person_hips_above_source_seat_m"] = float(hips[:, 1].mean() - info["source_seat_m"])
    return d


# -------------------------------------------------------------------------------- pictures


def make_plots(results, info, out):
    plots = []
    t = results["ours"]["frames"]["frame"]
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for m in results:
        f = results[m]["frames"]
        ax.plot(f["frame"], f["contact_error_cm"], label=METHOD_LABEL[m], color=METHOD_COLOR[m])
    ax.set_xlabel("frame")
    ax.set_ylabel("contact distance error (cm)")
    ax.set_title("|d(avatar, I2) - d(person, I1)|, mean over joints in contact")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "contact_error.png"), dpi=110)
    plt.close(fig)
    plots.append(("Per-frame contact error", "contact_error.png"))

    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(t, results["ours"]["frames"]["pelvis_y_person_m"], label="person (source)", color="k", ls="--", zorder=5)
    for m in results:
        f = results[m]["frames"]
        ax.plot(f["frame"], f["pelvis_y_avatar_m"], label=METHOD_LABEL[m], color=METHOD_COLOR[m])
    if info.get("source_seat_m") is not None:
        ax.axhline(info["source_seat_m"], color="k", lw=0.8, ls=":", label="source seat top")
    if info.get("target_seat_m") is not None:
        ax.axhline(info["target_seat_m"], color="tab:red", lw=0.8, ls=":", label="target seat top")
    ax.set_xlabel("frame")
    ax.set_ylabel("height (m)")
    ax.set_title("pelvis (root role joint) height vs seat height" if info["kind"] == "chair"
                 else "wrist (root role joint) height")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pelvis_height.png"), dpi=110)
    plt.close(fig)
    plots.append(("Pelvis height vs seat height" if info["kind"] == "chair" else "Wrist height", "pelvis_height.png"))

    fig, ax = plt.subplots(figsize=(6, 3.4))
    ms = results["ours"]["frames"]["solve_ms"]
    ax.hist(ms, bins=30, color=METHOD_COLOR["ours"])
    ax.set_xlabel("solve time per frame (ms): map + LM solve + follower")
    ax.set_ylabel("frames")
    ax.set_title(f"ours: median {np.median(ms):.3f} ms, max {ms.max():.3f} ms")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "solve_time.png"), dpi=110)
    plt.close(fig)
    plots.append(("Solve time histogram", "solve_time.png"))

    fig, ax = plt.subplots(figsize=(8, 3.2))
    for m in results:
        f = results[m]["frames"]
        ax.plot(f["frame"], 100 * f["bone_error_m"], label=METHOD_LABEL[m], color=METHOD_COLOR[m])
    ax.set_xlabel("frame")
    ax.set_ylabel("max bone length error (cm)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bone_error.png"), dpi=110)
    plt.close(fig)
    plots.append(("Bone length error per frame", "bone_error.png"))
    return plots


def pick_key_frames(results, requested, window=None):
    n = len(results["ours"]["frames"]["frame"])
    if requested:
        return [min(max(0, int(k)), n - 1) for k in requested]
    y = results["ours"]["frames"]["pelvis_y_person_m"]
    mask = windowed_seated_phase(y, window)
    first = int(np.argmax(mask)) if mask.any() else n // 2
    start = 1 if n > 1 else 0
    mid = (start + first) // 2
    return sorted(set([start, mid, first + int(mask.sum()) // 2]))


def draw(ax, mesh, joints, parents, color, title, limits, view):
    v, f = mesh
    # Object frame (+Y up) shown with y as the vertical axis: plot (x, z, y).
    tris = v[f][:, :, [0, 2, 1]]
    ax.add_collection3d(Poly3DCollection(tris, facecolor=(0.8, 0.75, 0.65, 0.35), edgecolor=(0.4, 0.35, 0.3, 0.15),
                                         linewidths=0.2))
    for j, p in enumerate(parents):
        if p >= 0:
            a, b = joints[p], joints[j]
            ax.plot([a[0], b[0]], [a[2], b[2]], [a[1], b[1]], color=color, lw=2)
    ax.scatter(joints[:, 0], joints[:, 2], joints[:, 1], color=color, s=6)
    (x0, x1), (z0, z1), (y0, y1) = limits
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_zlim(y0, y1)
    ax.set_box_aspect((x1 - x0, z1 - z0, y1 - y0))
    ax.view_init(elev=view[0], azim=view[1])
    ax.set_title(title, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_zticks([])


def render_key_frames(results, info, src_mesh, tgt_mesh, out, requested, view=None, window=None):
    """Key frames with matplotlib's 3-D axes: the source person on I1, then the target object
    I2 with each method's avatar. Object frames; the person is moved into the source object's
    frame and the avatar lives in the target's, so the columns are directly comparable."""
    keys = pick_key_frames(results, requested, window)
    parents = results["ours"]["positions"].parents
    pts = np.concatenate([results[m]["positions"].avatar[keys].reshape(-1, 3) for m in results] +
                         [results["ours"]["positions"].person[keys].reshape(-1, 3), src_mesh[0], tgt_mesh[0]])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.05 * float((hi - lo).max())
    lo, hi = lo - pad, hi + pad
    if info["kind"] != "glass":
        lo[1] = 0.0
    limits = ((lo[0], hi[0]), (lo[2], hi[2]), (lo[1], hi[1]))
    if not view:
        view = (8, 25) if info["kind"] != "glass" else (20, -60)
    cols = [("source: person on I1", None)] + [(METHOD_LABEL[m], m) for m in results]
    fig = plt.figure(figsize=(3.2 * len(cols), 3.4 * len(keys)))
    for r, k in enumerate(keys):
        for c, (title, m) in enumerate(cols):
            ax = fig.add_subplot(len(keys), len(cols), r * len(cols) + c + 1, projection="3d")
            if m is None:
                draw(ax, src_mesh, results["ours"]["positions"].person[k], parents, "k", f"frame {k} — {title}",
                     limits, view)
            else:
                draw(ax, tgt_mesh, results[m]["positions"].avatar[k], parents, METHOD_COLOR[m],
                     f"frame {k} — {title}", limits, view)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "key_frames.png"), dpi=90)
    plt.close(fig)
    return keys


# --------------------------------------------------------------------------------- reports


def fmt(x, nd=2):
    if x is None:
        return "—"
    if isinstance(x, float):
        if math.isnan(x):
            return "—"
        return f"{x:.{nd}f}" if abs(x) >= 10 ** (-nd) or x == 0 else f"{x:.2e}"
    return str(x)


def metric_rows(summary):
    M = summary["methods"]
    methods = list(M)
    D = summary.get("derived", {})

    def g(m, *path):
        v = M[m]
        for p in path:
            v = v.get(p) if isinstance(v, dict) else None
        return v

    rows = [
        ("contact distance error, mean (cm)", [g(m, "contact_distance_error_cm", "mean") for m in methods], 2),
        ("contact distance error, p95 (cm)", [g(m, "contact_distance_error_cm", "p95") for m in methods], 2),
    ]
    if summary["kind"] == "chair":
        rows += [
            ("contact distance error, seated phase (cm)", [D.get(m, {}).get("contact_error_seated_cm") for m in methods], 2),
            ("pelvis height, seated phase (m)", [D.get(m, {}).get("pelvis_y_seated_m") for m in methods], 3),
        ]
        if summary.get("target_seat_m") is not None:
            rows.append((f"hip joints above target seat, seated (m; person above source seat: "
                         f"{fmt(D.get('person_hips_above_source_seat_m'), 3)})",
                         [D.get(m, {}).get("hips_above_target_seat_m") for m in methods], 3))
        if "person_hips_above_i1_below_m" in D:
            rows.append((f"surface of I2 below the seated hips (m; I1 below the person's: "
                         f"{fmt(D.get('i1_below_person_hips_m'), 3)})",
                         [D.get(m, {}).get("i2_below_hips_m") for m in methods], 3))
            rows.append((f"hip joints above the surface of I2 below them, seated (m; person above I1: "
                         f"{fmt(D.get('person_hips_above_i1_below_m'), 3)})",
                         [D.get(m, {}).get("hips_above_i2_below_m") for m in methods], 3))
        rows.append((f"knee separation, seated (m; person: {fmt(D.get('person_knee_separation_seated_m'), 3)})",
                     [D.get(m, {}).get("knee_separation_seated_m") for m in methods], 3))
    rows += [
        ("bone length error, max (m)", [g(m, "bone_length_error_m") for m in methods], 4),
        ("bone length error, mean of per-frame max (m)", [g(m, "bone_length_error_mean_m") for m in methods], 4),
        ("body-part direction error, mean (deg)", [g(m, "direction_error_deg", "mean") for m in methods], 2),
        ("penetration into I2, max (cm)", [g(m, "penetration_cm", "max") for m in methods], 2),
        ("penetrating joint-frames", [g(m, "penetration_cm", "joint_frames") for m in methods], 0),
        ("balance agreement (balanced source frames kept balanced)",
         [g(m, "balance_agreement") if g(m, "balanced_source_frames") else None for m in methods], 3),
        ("foot sliding (cm per floor-contact frame)", [g(m, "foot_sliding_cm_per_contact_frame") for m in methods], 3),
        ("jitter, mean joint acceleration (m/s²)", [g(m, "jitter_m_per_s2", "avatar") for m in methods], 2),
        ("time per frame, median (ms)", [g(m, "solve_time", "median_ms") for m in methods], 3),
        ("time per frame, p99 (ms)", [g(m, "solve_time", "p99_ms") for m in methods], 3),
    ]
    return rows


def write_report(sc, summary, plots, keys, out):
    L = [f"# {summary['title']}", "", sc.get("description", "").strip(), ""]
    if sc.get("expect"):
        L += ["**What it is meant to show** (written before running; the numbers below are measured):",
              sc["expect"].strip(), ""]
    mp = summary.get("map", {})
    L += ["## Setup", "",
          f"- motion: {summary['motion']}",
          f"- source object: {json.dumps(sc.get('source') or sc.get('pair_spec'))}; placed in the capture at "
          f"(x, y, z, yaw°) = {fmt_pose(summary['source_pose'])}",
          f"- target object: {json.dumps(sc.get('target') or sc.get('pair_spec'))}; output placed at "
          f"{fmt_pose(summary['target_pose'])}",
          f"- preset: {sc.get('preset', 'chair')}"]
    if "derived_placement" in summary:
        d = summary["derived_placement"]
        L.append(f"- source chair derived from the clip's seated phase (hip joints {HIP_ABOVE_SEAT_M} m above the "
                 f"seat top, {HIP_BEHIND_SEAT_CENTRE_M} m behind its centre, front along the pelvis's facing): seat "
                 f"height {d['seat_height_m']:.3f} m, origin ({d['x_m']:.3f}, {d['z_m']:.3f}) m, yaw {d['yaw_deg']:.1f}°")
        if d.get("floor_height_m"):
            L.append(f"- the clip's floor is at y = {d['floor_height_m']:.3f} m (5th percentile of each frame's lowest "
                     "joint); the seat height is measured from it and the source object stands on it")
        if "source_scale" in d:
            L.append(f"- raw source mesh: scaled by {d['source_scale']:.4f} so that its seat top comes to the derived "
                     f"height; its seat centre {d['seat_centre_z_m']:.3f} m in front of its origin (after scaling)")
    if summary.get("seat_window"):
        L.append(f"- seated phase looked for in frames {summary['seat_window'][0]}..{summary['seat_window'][1]} "
                 "(seat_window)")
    if summary.get("source_seat_m") is not None:
        L.append(f"- seat heights: source {summary['source_seat_m']:.3f} m, target {summary['target_seat_m']:.3f} m")
    L.append(f"- spatial map: {mp.get('tets', '?')} tets, inverted tets {mp.get('inverted_tets_before', '?')} → "
             f"{mp.get('inverted_tets_after', '?')} after the fold-free stage"
             + (f" (fold-free: {mp.get('fold_free')})" if "fold_free" in mp else "")
             + f"; offline {summary['offline_s']:.1f} s (objects + map)")
    pr = summary.get("pair_report")
    if pr:
        c = pr.get("correspond") or {}
        L.append(f"- raw-mesh pipeline (hoi-preprocess pair --allow-folds): the map's target surface I2 is the source "
                 f"surface deformed onto the cleaned target (O1''), {fmt(100 * (c.get('mean_residual_m') or 0))} cm from "
                 f"it on average (max {fmt(100 * (c.get('max_residual_m') or 0))} cm, back "
                 f"{fmt(100 * (c.get('mean_back_residual_m') or 0))} / {fmt(100 * (c.get('max_back_residual_m') or 0))} cm), "
                 f"{c.get('frozen_vertices', '?')} vertices frozen by the flip guard; {pr.get('unfixable_inverted_tets', '?')} "
                 "of the inverted tets are unfixable. The key frames and every metric use this I2, so they show the "
                 "target as the map sees it, not the raw target mesh.")
    D = summary.get("derived", {})
    if summary["kind"] == "chair":
        L.append(f"- seated phase (person's pelvis within 3 cm of its lowest): {D.get('seated_frames', 0)} frames from "
                 f"frame {D.get('seated_first_frame', '—')}")
    L += ["", "## Metrics (baselines side by side)", "",
          "| metric | " + " | ".join(METHOD_LABEL[m] for m in summary["methods"]) + " |",
          "|---|" + "---|" * len(summary["methods"])]
    for label, vals, nd in metric_rows(summary):
        L.append(f"| {label} | " + " | ".join(fmt(v, nd) for v in vals) + " |")
    L += ["", "Definitions: contact error is |d(avatar, I2) − d(person, I1)| for the joints within the contact "
          "distance of I1; bone length error compares every bone with the skeleton's rest length; balance: the "
          "ground projection of the CoM (de Leva masses) inside the hull of the joints touching the floor or the "
          "object, judged on each side by the same rule; copy's time is 0 (nothing to do), no-IK's is the map "
          "queries alone. The no-IK avatar has no joint rotations, so it is not written as BVH.", ""]
    for title, png in plots:
        L += [f"### {title}", "", f"![{title}]({png})", ""]
    L += ["### Key frames", "",
          f"Frames {', '.join(map(str, keys))}: the source person on the source object, then the target object with "
          "each method's avatar (object frames, side view). Rendered with matplotlib's 3-D axes (skeleton as "
          "segments, object as a translucent mesh): the browser viewer is being built in parallel (issue 6, "
          "another branch) and this renderer needs nothing but Debian's python3-matplotlib, headless.", "",
          "![key frames](key_frames.png)", "",
          "Files: `metrics.json` (everything above, plus each method's full hoi-retarget metrics), `ours.bvh`, "
          "`copy.bvh`, `work/` (meshes, map, per-frame CSVs, joint positions), `commands.log` (every command run).",
          ""]
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(L))


def fmt_pose(p):
    return "(" + ", ".join(f"{float(x):.3f}" for x in p) + ")"


def write_index(entries, out_root):
    L = ["# hoi evaluation", "", f"Generated {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} by "
         "`scripts/eval.sh --all`.", "",
         "| scenario | contact error mean, copy / no-IK / ours (cm) | bone error max no-IK / ours (m) | "
         "seated pelvis copy / ours vs target seat (m) | time/frame ours median (ms) | report |",
         "|---|---|---|---|---|---|"]
    for name, s, status in entries:
        if s is None:
            L.append(f"| {name} | {status} | | | | |")
            continue
        M, D = s["methods"], s.get("derived", {})
        ce = " / ".join(fmt(M[m]["contact_distance_error_cm"]["mean"]) for m in METHODS)
        be = f"{fmt(M['no-ik']['bone_length_error_m'], 4)} / {fmt(M['ours']['bone_length_error_m'], 4)}"
        if s.get("target_seat_m") is not None:
            pel = (f"{fmt(D.get('copy', {}).get('pelvis_y_seated_m'), 3)} / "
                   f"{fmt(D.get('ours', {}).get('pelvis_y_seated_m'), 3)} (seat {s['target_seat_m']:.3f})")
        else:
            pel = "—"
        L.append(f"| {s['title']} | {ce} | {be} | {pel} | {fmt(M['ours']['solve_time']['median_ms'], 3)} | "
                 f"[{name}/report.md]({name}/report.md) |")
    with open(os.path.join(out_root, "index.md"), "w") as fh:
        fh.write("\n".join(L) + "\n")


# ---------------------------------------------------------------------- ground-truth tool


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
            "ankle_above_seat_m", "ankle_forward_of_seat_centre_m", "hip_flexion_deg", "knee_flexion_deg"]
    res["error_vs_real_b"] = {m: {k: res[m][k] - res["real_b"][k] for k in keys} for m in METHODS}
    with open(os.path.join(out, "metrics.json"), "w") as fh:
        json.dump(res, fh, indent=2)
    # Plot: pelvis height over time, retargeted vs real B (time from each seated phase's start).
    fig, ax = plt.subplots(figsize=(8, 3.6))
    fa0, fb0 = int(np.argmax(a["mask"])), int(np.argmax(b["mask"]))
    ta = np.arange(len(runs["ours"].frames)) - fa0
    tb = np.arange(len(b["pos"].frames)) - fb0
    for m in METHODS:
        ax.plot(ta, runs[m].role("avatar", "pelvis")[:, 1], color=METHOD_COLOR[m], label=f"A → seat B: {METHOD_LABEL[m]}")
    ax.plot(tb, b["pos"].role("person", "pelvis")[:, 1], color="k", ls="--", label="real B")
    ax.axhline(b["seat_m"], color="tab:red", lw=0.8, ls=":", label="seat B top")
    ax.set_xlabel("frames from the start of the seated phase")
    ax.set_ylabel("pelvis height (m)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pelvis_vs_real.png"), dpi=110)
    plt.close(fig)
    write_groundtruth_report(res, keys, out)
    return res


def write_groundtruth_report(res, keys, out):
    same_person = os.path.basename(res["clip_a"]).split("_")[0] == os.path.basename(res["clip_b"]).split("_")[0]
    L = ["# Ground truth: a retargeted sit against a real sit at the target height", "",
         f"Clip A `{res['clip_a']}` sits on a seat of {res['seat_a_m']:.3f} m; it is retargeted onto a template chair "
         f"with a {res['seat_b_m']:.3f} m seat and compared, over each clip's seated phase (pelvis within 3 cm of its "
         f"lowest: {res['seated_frames_a']} frames of A, {res['seated_frames_b']} of B), with clip B "
         f"`{res['clip_b']}`, a real sit at that height.",
         "",
         f"Seat heights from the clips (hip joints {HIP_ABOVE_SEAT_M} m above the seat top): A "
         f"{res['seat_a_estimate_m']:.3f} m, B {res['seat_b_estimate_m']:.3f} m. Both seats are aligned: A's "
         "avatar is measured in the target chair's frame, B in a seat frame placed under B's seated hips by the same "
         "rule (origin below the seat centre, +Z the way the pelvis faces, y from the seat top).", ""]
    if not same_person:
        L += ["**Different people.** A and B are different subjects: bone lengths differ (leg length "
              f"A {res['ours']['leg_length_m']:.3f} m, B {res['real_b']['leg_length_m']:.3f} m), so knee and ankle "
              "positions are not directly comparable and are also given divided by leg length; the comparable "
              "quantities are the pelvis/hips above the seat and the hip and knee angles. How far forward the feet "
              "are placed is a personal choice too.", ""]
    L += ["| seated phase, mean | real A on seat A | " + " | ".join(f"A→B {METHOD_LABEL[m]}" for m in METHODS) +
          " | real B | ours − real B |", "|---|---|" + "---|" * len(METHODS) + "---|---|"]
    for k in keys:
        unit_deg = k.endswith("deg")
        nd = 1 if unit_deg else 3
        L.append(f"| {k} | {fmt(res['real_a_on_seat_a'][k], nd)} | " + " | ".join(fmt(res[m][k], nd) for m in METHODS)
                 + f" | {fmt(res['real_b'][k], nd)} | {fmt(res['error_vs_real_b']['ours'][k], nd)} |")
    if not same_person:
        for k in ("knee_forward_of_seat_centre_m", "ankle_forward_of_seat_centre_m", "knee_above_seat_m"):
            la, lb = res["ours"]["leg_length_m"], res["real_b"]["leg_length_m"]
            L.append(f"| {k} / leg length | {fmt(res['real_a_on_seat_a'][k] / la, 3)} | " +
                     " | ".join(fmt(res[m][k] / la, 3) for m in METHODS) + f" | {fmt(res['real_b'][k] / lb, 3)} | "
                     f"{fmt(res['ours'][k] / la - res['real_b'][k] / lb, 3)} |")
    L += ["", "![pelvis height](pelvis_vs_real.png)", "",
          "`metrics.json` holds every number; `commands.log` every command.", ""]
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(L))


# ------------------------------------------------------------------------------------ main


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(REPO, "eval"), help="output root (default eval/)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("scenarios", nargs="+")
    a = sub.add_parser("all")
    a.add_argument("--scenarios", default=os.path.join(REPO, "eval", "scenarios"))
    a.add_argument("--no-groundtruth", action="store_true")
    g = sub.add_parser("groundtruth")
    g.add_argument("--clip-a", required=True)
    g.add_argument("--seat-a", required=True, help="metres, or 'auto' (from the clip's seated hips)")
    g.add_argument("--clip-b", required=True)
    g.add_argument("--seat-b", required=True, help="metres, or 'auto'")
    g.add_argument("--joint-map", default="", help="hoi-retarget --joint-map for both clips (default auto)")
    g.add_argument("--frames-a", default="", help="START:END frames of A to look for the seated phase in")
    g.add_argument("--frames-b", default="", help="START:END frames of B to look for the seated phase in")
    g.add_argument("--skeleton-a", default="", help="ASF skeleton when clip A is an AMC")
    g.add_argument("--skeleton-b", default="", help="ASF skeleton when clip B is an AMC")
    g.add_argument("--name", default="groundtruth")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.cmd == "groundtruth":
        try:
            res = groundtruth(args)
        except Skip as e:
            print(f"skip: {e}")
            return 0
        except (ValueError, RuntimeError) as e:
            print(f"hoi_eval groundtruth: {e}", file=sys.stderr)
            return 1
        print(json.dumps(res["error_vs_real_b"]["ours"], indent=1))
        print(f"report: {os.path.join(args.out, args.name, 'report.md')}")
        return 0
    paths = args.scenarios if args.cmd == "run" else sorted(
        os.path.join(args.scenarios, f) for f in os.listdir(args.scenarios) if f.endswith((".yaml", ".yml")))
    entries, failed = [], 0
    for p in paths:
        name = os.path.splitext(os.path.basename(p))[0]
        t0 = time.monotonic()
        try:
            s = run_scenario(p, args.out)
            entries.append((s["scenario"], s, "ok"))
            M = s["methods"]
            print(f"{s['scenario']}: contact error copy/no-ik/ours "
                  + "/".join(fmt(M[m]["contact_distance_error_cm"]["mean"]) for m in METHODS)
                  + f" cm, bone error no-ik/ours {fmt(M['no-ik']['bone_length_error_m'], 4)}/"
                  f"{fmt(M['ours']['bone_length_error_m'], 4)} m ({time.monotonic() - t0:.1f} s)", flush=True)
        except Skip as e:
            entries.append((name, None, f"skipped: {e}"))
            print(f"skip: {e}", flush=True)
        except Exception as e:  # one failing scenario must not hide the others
            failed += 1
            entries.append((name, None, f"FAILED: {e}"))
            print(f"{name}: FAILED: {e}", file=sys.stderr, flush=True)
    if args.cmd == "all":
        if not args.no_groundtruth:
            for gt in groundtruth_defaults(args.out):
                try:
                    groundtruth(gt)
                    entries.append((gt.name, None, f"ground truth: [{gt.name}/report.md]({gt.name}/report.md)"))
                except Skip as e:
                    entries.append((gt.name, None, f"skipped: {e}"))
                except Exception as e:
                    failed += 1
                    entries.append((gt.name, None, f"FAILED: {e}"))
                    print(f"{gt.name}: FAILED: {e}", file=sys.stderr, flush=True)
        write_index(entries, args.out)
        print(f"index: {os.path.join(args.out, 'index.md')}")
    return 1 if failed else 0


def groundtruth_defaults(out_root):
    """The shipped ground-truth comparisons (real data; skipped when absent)."""
    d = os.path.join(data_dir(), "motions", "cmu_sit")
    out = []
    for name, a, b in (("groundtruth_75_17_to_143_18", "75_17_30fps.bvh", "143_18_30fps.bvh"),
                       ("groundtruth_75_17_to_75_20", "75_17_30fps.bvh", "75_20_30fps.bvh")):
        out.append(argparse.Namespace(clip_a=os.path.join(d, a), seat_a="auto", clip_b=os.path.join(d, b),
                                      seat_b="auto", joint_map="", skeleton_a="", skeleton_b="", frames_a="", frames_b="",
                                      name=name,
                                      out=out_root))
    return out


if __name__ == "__main__":
    sys.exit(main())
