"""Real sits on real seats, judged on the raw target (docs/evaluation.md, "Seat matrix").

A real clip of a person sitting down (default CMU 143_18) is placed on each shared real seat
in turn, and retargeted onto each other seat through the whole product — `hoi-preprocess pair`
(with its fidelity gate) and `hoi-retarget` — for every ordered pair. Each result is measured
against the *raw* target mesh, the object the user sees:

  hips       the avatar's hip joints above the target's seat top, minus the person's above the
             source's (seated phase, mean of the two hip joints): within 2 cm
  inside     the deepest any avatar joint goes inside the raw target (signed distance,
             `hoi-preprocess distance`), over every frame: at most 1 cm
  feet       while the person's foot joints (ankles, toes) are on the floor (within 1 cm of
             their 5th-percentile height; frame 0, CMU's T-pose, left out), the avatar's foot
             joints' height minus the person's (95th percentile of the absolute difference):
             within 1 cm
  fold-free  the map was written (pair exit 0: fold-free and faithful)

Beside it, the unretargeted copy: the person's joints unchanged in the target's frame.

Placement: the identity pass gives the seated hips (eval.metrics.derive_seat_placement, the
rule of the template scenarios: seat top 9 cm below them, its centre 2 cm in front); each
source seat is scaled uniformly so that its seat top — found on the raw mesh by
`hoi-preprocess import --regions` — comes to that height, its seat centre under the hips. The
target is the real object at its own size, at the same place.
"""
import json
import os
import time

import numpy as np
import yaml

from .common import Skip, data_dir, fresh_output, run, tool
from .metrics import derive_seat_placement, seated_phase
from .readers import Positions

# name -> (mesh relative to objects/, yaw turning its front to +Z; units and up from the file)
SEATS = {
    "chairA": ("chairs/aws_ChairA_01/aws_ChairA_01_visual.dae", 90),
    "chairD": ("chairs/aws_ChairD_01/aws_ChairD_01_visual.dae", -90),
    "sofaB": ("chairs/aws_SofaB_01/aws_SofaB_01_visual.dae", -90),
    "stool": ("chairs/polyhaven_painted_wooden_stool/painted_wooden_stool_1k.gltf", 0),
    "sofa03": ("sofas/polyhaven_sofa_03/sofa_03_1k.gltf", 0),
}
HIPS_M, INSIDE_M, FEET_M = 0.02, 0.01, 0.01


def _seat_of(name, work, log):
    """Places the raw seat as the pair spec will and finds its seat top: (mesh path, metres per
    file unit, yaw, seat top y, seat centre z, placed OBJ)."""
    rel, yaw = SEATS[name]
    mesh = os.path.join(data_dir(), "objects", rel)
    if not os.path.exists(mesh):
        raise Skip(f"{mesh} absent")
    placed = os.path.join(work, f"{name}.obj")
    regions = os.path.join(work, f"{name}_regions.json")
    _, out = run([tool("hoi-preprocess"), "import", "--in", mesh, "--center", "--yaw-deg", str(yaw), "--kind", "seat",
                  "--regions", regions, "--out", placed], log)
    mpu = float(out.split(" m per unit")[0].rsplit(",", 1)[1].split()[-1])
    with open(regions) as fh:
        r = json.load(fh)
    seat = next(g for g in r["regions"] if g["name"] == "seat")
    centre = next(p["position_m"] for p in seat["points"] if p["name"] == "seat_center")
    return {"mesh": mesh, "mpu": mpu, "yaw": yaw, "seat_y": centre[1], "seat_z": centre[2], "placed": placed}


def _scaled_obj(path, scale, work, name):
    """The placed source seat at the scale the pair spec gives it (its OBJ scaled about the origin,
    as the spec's units scale it before the centring, which keeps y = 0 and the centre)."""
    out = os.path.join(work, f"{name}_x{scale:.4f}.obj")
    if not os.path.exists(out):
        with open(path) as fh, open(out, "w") as of:
            for line in fh:
                if line.startswith("v "):
                    x, y, z = (float(t) * scale for t in line.split()[1:4])
                    of.write(f"v {x:.6f} {y:.6f} {z:.6f}\n")
                else:
                    of.write(line)
    return out


def _hips(pos, which):
    return 0.5 * (pos.role(which, "left_hip") + pos.role(which, "right_hip"))


def _feet(pos, which):
    roles = [r for r in ("left_ankle", "right_ankle", "left_foot", "right_foot") if r in pos.role_to_joint]
    return np.stack([pos.role(which, r)[:, 1] for r in roles], axis=1)  # frames x feet (heights)


def _inside_depth(points, mesh, work, tag, log):
    """Deepest penetration (metres, >= 0) of `points` (n x 3) into `mesh`, how many are more than
    INSIDE_M inside, and the index of the deepest."""
    csv = os.path.join(work, f"{tag}_points.csv")
    out = os.path.join(work, f"{tag}_distances.csv")
    np.savetxt(csv, points, delimiter=",", fmt="%.6f")
    run([tool("hoi-preprocess"), "distance", "--mesh", mesh, "--points", csv, "--out", out], log)
    d = np.loadtxt(out, skiprows=1, ndmin=1)
    return float(max(0.0, -d.min())), int((d < -INSIDE_M).sum()), int(d.argmin())


def _measure(pos, source_seat_y, target_seat_y, target_mesh, work, tag, log, copy=False):
    """The criteria for one retargeted clip (copy: the person's joints as the avatar's). Also the
    deepest joint's name (most often a hand pressed on the seat or an armrest)."""
    av = "person" if copy else "avatar"
    seated = seated_phase(pos.role("person", "pelvis")[:, 1])
    person_hips = float(_hips(pos, "person")[seated, 1].mean() - source_seat_y)
    avatar_hips = float(_hips(pos, av)[seated, 1].mean() - target_seat_y)
    arr = pos.person if copy else pos.avatar
    step = max(1, len(arr) // 600)  # every frame up to 600, else evenly spaced
    depth, inside, deepest = _inside_depth(arr[::step].reshape(-1, 3), target_mesh, work, tag, log)
    pf, af = _feet(pos, "person")[1:], _feet(pos, av)[1:]
    on_floor = pf <= np.percentile(pf, 5, axis=0, keepdims=True) + 0.01
    feet = float(np.percentile(np.abs(af - pf)[on_floor], 95)) if on_floor.any() else float("nan")
    return {"person_hips_above_seat_m": person_hips, "avatar_hips_above_seat_m": avatar_hips,
            "hips_error_m": avatar_hips - person_hips, "inside_max_m": depth, "joints_inside": inside,
            "deepest_joint": pos.names[deepest % len(pos.names)],
            "feet_error_p95_m": feet, "seated_frames": int(seated.sum())}


CRITERIA = ("map", "hips", "inside", "feet")


def _verdicts(row):
    """Each criterion: True (met), False (not met)."""
    o = row.get("ours")
    return {"map": row["pair_exit"] == 0,
            "hips": bool(o) and abs(o["hips_error_m"]) <= HIPS_M,
            "inside": bool(o) and o["inside_max_m"] <= INSIDE_M,
            "feet": bool(o) and o["feet_error_p95_m"] <= FEET_M}


def seat_matrix(args):
    names = [n.strip() for n in args.seats.split(",") if n.strip()]
    for n in names:
        if n not in SEATS:
            raise ValueError(f"unknown seat '{n}' (known: {', '.join(SEATS)})")
    clip = args.clip or os.path.join(data_dir(), "motions", "cmu_sit", "143_18_30fps.bvh")
    if not os.path.exists(clip):
        raise Skip(f"{clip} absent")
    out, work, log = fresh_output(args.out, args.name)
    pre, ret = tool("hoi-preprocess"), tool("hoi-retarget")
    seats = {n: _seat_of(n, work, log) for n in names}
    ident = os.path.join(work, "identity_positions.csv")
    run([ret, "--motion", clip, "--positions", ident, "--preset", "chair"], log)
    ident_pos = Positions(ident)
    _, _, _, seat_h, _ = derive_seat_placement(ident_pos, None, 0.0, 0.0)
    rows = []
    for s in names:
        scale = seat_h / seats[s]["seat_y"]
        x, z, yaw, _, _ = derive_seat_placement(ident_pos, None, 0.0, seats[s]["seat_z"] * scale)
        pose = f"{x:.6f},0,{z:.6f},{yaw:.6f}"
        for t in names:
            if t == s:
                continue
            try:
                row = _run_pair(s, t, seats, seat_h, scale, pose, clip, work, log, pre, ret)
            except RuntimeError as e:  # a tool failed: the pair fails, the others still run
                row = {"source": s, "target": t, "scale": scale, "pair_exit": -1, "pair_s": 0.0, "error": str(e),
                       "source_seat_m": seat_h, "target_seat_m": seats[t]["seat_y"], "target_seat_fidelity_p95_m": None,
                       "copy": None, "person_inside_source_m": None, "person_deepest_joint": "", "passed": False,
                       "criteria": {c: False for c in CRITERIA}}
            rows.append(row)
            o = row.get("ours")
            print(f"{s} -> {t}: pair exit {row['pair_exit']} ({row['pair_s']:.1f} s)"
                  + (f", hips {100 * o['hips_error_m']:+.1f} cm (copy {100 * row['copy']['hips_error_m']:+.1f}),"
                     f" inside {100 * o['inside_max_m']:.1f} cm ({o['deepest_joint']}; the person in the source"
                     f" {100 * row['person_inside_source_m']:.1f}), feet {100 * o['feet_error_p95_m']:.1f} cm" if o else
                     f": {row['error'][:160]}")
                  + (" — ok" if row["passed"] else " — FAILS " + ",".join(c for c, v in row["criteria"].items() if not v)),
                  flush=True)
    with open(os.path.join(out, "seats.json"), "w") as fh:
        json.dump({"clip": clip, "seat_height_m": seat_h, "criteria": {"hips_m": HIPS_M, "inside_m": INSIDE_M,
                   "feet_m": FEET_M}, "pairs": rows}, fh, indent=2, default=float)
    _write_report(out, clip, seat_h, rows)
    return rows


def _run_pair(s, t, seats, seat_h, scale, pose, clip, work, log, pre, ret):
    """One ordered pair: the pair spec, `pair`, `hoi-retarget`, the measures."""
    tag = f"{s}_to_{t}"
    spec = {"version": 1,
            "source": {"mesh": seats[s]["mesh"], "units": seats[s]["mpu"] * scale, "up": "file",
                       "placement": {"center": True, "yaw_deg": seats[s]["yaw"]}},
            "target": {"mesh": seats[t]["mesh"], "units": seats[t]["mpu"], "up": "file",
                       "placement": {"center": True, "yaw_deg": seats[t]["yaw"]}},
            "floor": True, "kind": "seat"}
    spec_path = os.path.join(work, f"{tag}.yaml")
    with open(spec_path, "w") as fh:
        yaml.safe_dump(spec, fh, sort_keys=False)
    hoimap, report = os.path.join(work, f"{tag}.hoimap"), os.path.join(work, f"{tag}_report.json")
    t0 = time.monotonic()
    code, _ = run([pre, "pair", "--spec", spec_path, "--out", hoimap, "--report", report, "--progress=none"],
                  log, ok_codes=(0, 1, 2, 3, 4))
    pair_s = time.monotonic() - t0
    with open(report) as fh:
        rep = json.load(fh)
    row = {"source": s, "target": t, "scale": scale, "pair_exit": code, "pair_s": pair_s,
           "error": rep.get("error", ""), "source_seat_m": seat_h, "target_seat_m": seats[t]["seat_y"]}
    fid = {g["name"]: max(g["raw_to_inner_m"]["p95"], g["inner_to_raw_m"]["p95"])
           for g in rep.get("target", {}).get("regions", [])}
    row["target_seat_fidelity_p95_m"] = fid.get("seat")
    positions = os.path.join(work, f"{tag}_positions.csv")
    if code == 0:
        run([ret, "--motion", clip, "--map", hoimap, "--source-pose", pose, "--target-pose", pose,
             "--positions", positions, "--preset", "chair"], log)
    else:
        # No map: the copy still tells what the user would see without retargeting.
        run([ret, "--motion", clip, "--source-pose", pose, "--target-pose", pose, "--positions", positions,
             "--preset", "chair", "--baseline", "copy"], log)
    pos = Positions(positions)
    # The person on the source, measured the same way: what the placement rule leaves.
    src_depth, _, src_deepest = _inside_depth(pos.person[::max(1, len(pos.person) // 600)].reshape(-1, 3),
                                              _scaled_obj(seats[s]["placed"], scale, work, s), work,
                                              tag + "_person", log)
    row["person_inside_source_m"] = src_depth
    row["person_deepest_joint"] = pos.names[src_deepest % len(pos.names)]
    row["copy"] = _measure(pos, seat_h, seats[t]["seat_y"], seats[t]["placed"], work, tag + "_copy", log, copy=True)
    if code == 0:
        row["ours"] = _measure(pos, seat_h, seats[t]["seat_y"], seats[t]["placed"], work, tag, log)
    row["criteria"] = _verdicts(row)
    row["passed"] = all(row["criteria"].values())
    return row


def _cm(v, sign=False):
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "—"
    return f"{100 * v:+.1f}" if sign else f"{100 * v:.1f}"


def _write_report(out, clip, seat_h, rows):
    lines = ["# Seat matrix: real sits on real seats, judged on the raw target", "",
             f"Clip `{os.path.basename(clip)}`; the person's seat top at {seat_h:.3f} m (each source seat scaled to it). "
             f"Criteria: hips within {100 * HIPS_M:.0f} cm, no joint more than {100 * INSIDE_M:.0f} cm inside the raw "
             f"target, feet within {100 * FEET_M:.0f} cm while the person's are on the floor, the map written (fold-free, "
             "faithful). Figures in cm; the copy is the person's joints unchanged in the target's frame.", "",
             "| source → target | pair | s | seat p95 | hips ours | hips copy | inside ours | inside copy | person inside source | feet ours | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        o, c = r.get("ours"), r["copy"]
        if c is None:
            lines.append(f"| {r['source']} → {r['target']} | failed | — | — | — | — | — | — | — | — | fails |")
            continue
        lines.append(f"| {r['source']} → {r['target']} | exit {r['pair_exit']} | {r['pair_s']:.0f} | "
                     f"{_cm(r['target_seat_fidelity_p95_m'])} | {_cm(o['hips_error_m'], True) if o else '—'} | "
                     f"{_cm(c['hips_error_m'], True)} | {_cm(o['inside_max_m']) + ' ' + o['deepest_joint'] if o else '—'} | "
                     f"{_cm(c['inside_max_m'])} | {_cm(r['person_inside_source_m'])} {r['person_deepest_joint']} | "
                     f"{_cm(o['feet_error_p95_m']) if o else '—'} | "
                     f"{'ok' if r['passed'] else 'fails: ' + ', '.join(c for c, v in r['criteria'].items() if not v)} |")
    refused = [r for r in rows if r["pair_exit"] != 0]
    if refused:
        lines += ["", "Refused pairs (no map written, so nothing is served):", ""]
        lines += [f"- {r['source']} → {r['target']}: exit {r['pair_exit']}: {r['error']}" for r in refused]
    n = sum(r["passed"] for r in rows)
    lines += ["", f"{n} of {len(rows)} ordered pairs meet every criterion.", ""]
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(lines))
