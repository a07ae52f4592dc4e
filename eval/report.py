"""The Markdown reports: a scenario's report.md, the index of a whole run, the ground-truth
comparison's report.md."""
import json
import math
import os
import time

from .common import HIP_ABOVE_SEAT_M, HIP_BEHIND_SEAT_CENTRE_M, METHOD_LABEL, METHODS

def fmt(x, nd=2):
    if x is None:
        return "—"
    if isinstance(x, float):
        if math.isnan(x):
            return "—"
        return f"{x:.{nd}f}" if abs(x) >= 10 ** (-nd) or x == 0 else f"{x:.2e}"
    return str(x)


def fmt_pose(p):
    return "(" + ", ".join(f"{float(x):.3f}" for x in p) + ")"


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
    if summary["kind"] == "glass" and "person_tip_contact_frames" in D:
        rows += [
            (f"fingertip distance to the raw target minus the person's to the raw source, max (mm; criterion 3; "
             f"over {D['person_tip_contact_frames']} tip-frames in contact)",
             [D.get(m, {}).get("tip_raw_contact_error_max_mm") for m in methods], 2),
            ("the same, mean (mm)", [D.get(m, {}).get("tip_raw_contact_error_mean_mm") for m in methods], 2),
            ("deepest finger joint or bone midpoint inside the raw target (mm; criterion 2)",
             [D.get(m, {}).get("finger_deepest_in_raw_target_mm") for m in methods], 2),
            (f"thumb-index opening, mean (m; the person's: {fmt(D.get('person_thumb_index_opening_m'), 3)} at a "
             f"source radius of {fmt(D.get('source_radius_at_grip_m'), 3)} m)",
             [D.get(m, {}).get("thumb_index_opening_m") for m in methods], 3),
            ("target vessel's radius at the avatar's grip height (m)",
             [D.get(m, {}).get("target_radius_at_grip_m") for m in methods], 3),
        ]
    if summary["kind"] == "bike":
        rows += [
            ("hands on the grips: wrist-to-grip distance minus the person's, max (cm; criterion 1)",
             [D.get(m, {}).get("hands_on_grips_error_cm") for m in methods], 2),
            (f"feet on the pedals through the crank cycle, max (cm; criterion 1.5; the person on their own "
             f"bike: {fmt(D.get('person_feet_error_cm'), 2)})",
             [D.get(m, {}).get("feet_on_pedals_error_max_cm") for m in methods], 2),
            ("feet on the pedals, p95 (cm)", [D.get(m, {}).get("feet_on_pedals_error_p95_cm") for m in methods], 2),
            (f"hip joints above the saddle top against the person's, max (cm; criterion 2; person: "
             f"{fmt(D.get('person_hips_above_saddle_m'), 3)} m)",
             [D.get(m, {}).get("hips_above_saddle_error_max_cm") for m in methods], 2),
        ]
    rows += [
        ("bone length error, max (m)", [g(m, "bone_length_error_m") for m in methods], 4),
        ("bone length error, mean of per-frame max (m)", [g(m, "bone_length_error_mean_m") for m in methods], 4),
        ("body-part direction error, mean (deg)", [g(m, "direction_error_deg", "mean") for m in methods], 2),
        ("penetration into I2, max (cm)", [g(m, "penetration_cm", "max") for m in methods], 2),
        ("penetrating joint-frames", [g(m, "penetration_cm", "joint_frames") for m in methods], 0),
        ("penetration into the raw target, any joint, max (cm)",
         [g(m, "raw_penetration_cm", "max") if g(m, "raw_penetration_cm", "measured") else None for m in methods], 2),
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
    if mp.get("faithful") is False:
        L.append(f"- **the fidelity gate refuses this map** (written here with --allow-unfaithful): {mp.get('unfaithful')}")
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
          "segments, object as a translucent mesh), which needs nothing but Debian's python3-matplotlib, "
          "headless; the browser viewer shows the live daemon instead.", "",
          "![key frames](key_frames.png)", "",
          "Files: `metrics.json` (everything above, plus each method's full hoi-retarget metrics), `ours.bvh`, "
          "`copy.bvh`, `work/` (meshes, map, per-frame CSVs, joint positions), `commands.log` (every command run).",
          ""]
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(L))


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


def write_groundtruth_report(res, keys, out, gates):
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
    g = res["gates"]
    L += ["", "## Gates", "",
          "Each method's error against its reference over A's seated phase; the gate judges ours.", "",
          "| gate | bound | " + " | ".join(METHOD_LABEL[m] for m in METHODS) + " | ours meets it |",
          "|---|---|" + "---|" * len(METHODS) + "---|"]
    for k, (what, bound, unit) in gates.items():
        nd = 1 if unit == "deg" else 3
        L.append(f"| {k}: {what} | {bound} {unit} | " + " | ".join(fmt(g['errors'][m][k], nd) for m in METHODS)
                 + f" | {'yes' if g['passed'][k] else '**no**'} |")
    L += ["", "![pelvis height](pelvis_vs_real.png)", "",
          "`metrics.json` holds every number; `commands.log` every command.", ""]
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(L))
