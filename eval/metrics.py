"""Measures the evaluation computes itself from hoi-retarget's output: the seated phase, where a
seat lies under a real sitter, the clip's floor, the surface below the seated hips, and the
seated-phase figures of each method."""
import json
import math
import os

import numpy as np

from .common import HIP_ABOVE_SEAT_M, HIP_BEHIND_SEAT_CENTRE_M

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


def windowed_seated_phase(pelvis_y, window):
    """seated_phase, looked for only inside `window` (boolean mask or None)."""
    if window is None:
        return seated_phase(pelvis_y)
    return seated_phase(np.where(window, pelvis_y, np.inf)) & window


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


def derive_bike_metrics(results, work):
    """A ride judged on the bikes' landmarks (work/{source,target}_landmarks.json) and the balls
    of the feet's targets per frame (work/{source,target}_feet.csv, the target's at the source
    crank's phase): per method, the wrists' distance to the grips against the person's, the
    feet (SMPL foot joints) from their targets through the crank cycle, the hip joints above the
    saddle top against the person's; the criteria of the bike scenarios."""
    with open(os.path.join(work, "source_landmarks.json")) as fh:
        src = json.load(fh)
    with open(os.path.join(work, "target_landmarks.json")) as fh:
        tgt = json.load(fh)
    feet = {}
    for side in ("source", "target"):
        arr = np.loadtxt(os.path.join(work, f"{side}_feet.csv"), delimiter=",", skiprows=1, ndmin=2)
        feet[side] = (arr[:, 1:4], arr[:, 4:7])
    pos = results["ours"]["positions"]
    p = pos
    person_hips = 0.5 * (p.role("person", "left_hip") + p.role("person", "right_hip"))[:, 1] - src["saddle_top"][1]
    person_wrist = {s: np.linalg.norm(p.role("person", f"{s}_wrist") - np.array(src[f"{s}_grip"]), axis=1)
                    for s in ("left", "right")}
    d = {"person_hips_above_saddle_m": float(person_hips.mean()),
         "person_feet_error_cm": float(100 * max(
             np.linalg.norm(p.role("person", "left_foot") - feet["source"][0], axis=1).max(),
             np.linalg.norm(p.role("person", "right_foot") - feet["source"][1], axis=1).max()))}
    for method, r in results.items():
        q = r["positions"]
        n = min(len(q.frames), len(feet["target"][0]))
        hands = max(np.abs(np.linalg.norm(q.role("avatar", f"{s}_wrist")[:n] - np.array(tgt[f"{s}_grip"]), axis=1)
                           - person_wrist[s][:n]).max() for s in ("left", "right"))
        fe = np.concatenate([np.linalg.norm(q.role("avatar", "left_foot")[:n] - feet["target"][0][:n], axis=1),
                             np.linalg.norm(q.role("avatar", "right_foot")[:n] - feet["target"][1][:n], axis=1)])
        hips = 0.5 * (q.role("avatar", "left_hip") + q.role("avatar", "right_hip"))[:n, 1] - tgt["saddle_top"][1]
        e = d.setdefault(method, {})
        e["hands_on_grips_error_cm"] = float(100 * hands)
        e["feet_on_pedals_error_max_cm"] = float(100 * fe.max())
        e["feet_on_pedals_error_p95_cm"] = float(100 * np.percentile(fe, 95))
        e["hips_above_saddle_error_max_cm"] = float(100 * np.abs(hips - person_hips[:n]).max())
        e["hips_above_saddle_m"] = float(hips.mean())
    return d


FINGERS = ("thumb", "index", "middle", "ring", "pinky")


def signed_distances(points, mesh, work, tag, log):
    """Signed distance (m, negative inside) of `points` (n x 3) to `mesh` by `hoi-preprocess
    distance` (winding-number sign, robust to the scans' holes)."""
    from .common import run, tool
    csv = os.path.join(work, f"{tag}_points.csv")
    out = os.path.join(work, f"{tag}_distances.csv")
    np.savetxt(csv, points, delimiter=",", fmt="%.7f")
    run([tool("hoi-preprocess"), "distance", "--mesh", mesh, "--points", csv, "--out", out], log)
    return np.loadtxt(out, skiprows=1, ndmin=1)


def derive_hand_metrics(results, work, log, raw_source, raw_target, contact_m):
    """A grasp judged on the raw vessels (MANO-16: the fingertips are each finger's last joint):
    per method, the fingertips' distance to the raw target against the person's to the raw
    source over the frames in which the person's tip is within `contact_m` of it (criterion
    3 mm), the deepest any finger joint or bone midpoint goes inside the raw target (2 mm), and
    the thumb-index opening beside the radius of each vessel at the grip height (reported, no
    criterion: the grasp's geometry decides how the opening follows the radius)."""
    pos = results["ours"]["positions"]
    tips = [f"{f}3" for f in FINGERS if f"{f}3" in pos.role_to_joint]
    if not tips:
        return {}
    n = len(pos.frames)
    person_tips = np.stack([pos.role("person", t) for t in tips], axis=1)  # n x 5 x 3
    d_person = signed_distances(person_tips.reshape(-1, 3), raw_source, work, "person_tips", log).reshape(n, -1)
    touching = d_person < contact_m
    # The vessels' radius at the grip height: from the axis (x = z = 0) out to a point 0.3 m
    # away in the direction of the tips' centre, minus that point's distance to the mesh.
    def radius(mesh, tips_xyz, tag):
        c = tips_xyz.reshape(-1, 3).mean(axis=0)
        h = np.hypot(c[0], c[2])
        u = np.array([c[0], 0.0, c[2]]) / (h if h > 1e-9 else 1.0)
        far = np.array([[0.3 * u[0], c[1], 0.3 * u[2]]])
        return float(0.3 - signed_distances(far, mesh, work, f"radius_{tag}", log)[0]), float(c[1])
    rs, hs = radius(raw_source, person_tips, "source")
    opening = lambda arr: np.linalg.norm(arr[:, 0] - arr[:, 1], axis=1)
    d = {"person_tip_contact_frames": int(touching.sum()), "source_radius_at_grip_m": rs,
         "source_grip_height_m": hs,
         "person_thumb_index_opening_m": float(opening(person_tips).mean()) if len(tips) >= 2 else None}
    bones = [(j, pos.parents[j]) for j in range(len(pos.names)) if pos.parents[j] >= 0 and pos.names[j] != "wrist"]
    for method, r in results.items():
        q = r["positions"]
        av_tips = np.stack([q.role("avatar", t) for t in tips], axis=1)
        d_av = signed_distances(av_tips.reshape(-1, 3), raw_target, work, f"{method}_tips", log).reshape(n, -1)
        err = np.abs(d_av - d_person)[touching]
        fingers = q.avatar[:, [j for j, _ in bones], :]
        mids = 0.5 * (q.avatar[:, [j for j, _ in bones], :] + q.avatar[:, [p for _, p in bones], :])
        samples = np.concatenate([fingers, mids], axis=1).reshape(-1, 3)
        inside = signed_distances(samples, raw_target, work, f"{method}_fingers", log)
        rt, ht = radius(raw_target, av_tips, f"target_{method}")
        e = d.setdefault(method, {})
        e["tip_raw_contact_error_max_mm"] = float(1000 * err.max()) if len(err) else None
        e["tip_raw_contact_error_mean_mm"] = float(1000 * err.mean()) if len(err) else None
        e["finger_deepest_in_raw_target_mm"] = float(1000 * max(0.0, -inside.min()))
        e["thumb_index_opening_m"] = float(opening(av_tips).mean()) if len(tips) >= 2 else None
        e["target_radius_at_grip_m"] = rt
        e["target_grip_height_m"] = ht
    return d
