"""One scenario end to end: objects, map, the three methods, metrics, plots, report.

Scenario YAML (eval/scenarios/*.yaml; every key documented in docs/evaluation.md):
  name, title, description   identify the scenario; description goes into the report
  kind                       chair | glass | bike (floor mode, seat-height plots / full ball /
                             floor mode, hands, feet and saddle against the target's landmarks)
  source, target             {template: chair|glass|bike, params: {seat_height: 0.45, ...}}
                             (params are hoi-preprocess template options, '_' for '-')
  pair_spec                  instead of templates (or with a template `source`, which then
                             replaces the spec's source mesh): a hoi-preprocess pair spec (raw meshes +
                             landmarks), run with --allow-folds and --allow-unfaithful (folds
                             and the fidelity gate's verdict are reported, not hidden)
  motion                     {procedural: sit, params: {...}} | {procedural: grasp,
                             params: {...}} | {procedural: ride, params: {cadence: 70, ...}}
                             (ride: on the source bike's template) | {file: PATH, skeleton: ASF, scale: S,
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
import json
import os
import time

import yaml

from .common import METHOD_COLOR, METHOD_LABEL, METHODS, REPO, Skip, data_dir, expand, fresh_output, run, tool
from .metrics import derive_bike_metrics, derive_hand_metrics, derive_metrics, derive_seat_placement, floor_height_auto, parse_window
from .plots import make_plots, render_key_frames
from .readers import Positions, read_frames_csv, read_obj
from .report import write_report

def template_args(spec):
    kind = spec["template"]
    if kind not in ("chair", "glass", "bike"):
        raise ValueError(f"unknown template '{kind}' (chair, glass or bike)")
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


def pair_spec_with_source(path, mesh, work):
    """A copy of a pair spec in `work` whose source is `mesh` (metres, +Y up, placed as made),
    the target's mesh path made absolute."""
    with open(path) as fh:
        spec = yaml.safe_load(fh)
    base = os.path.dirname(os.path.abspath(path))
    spec["target"]["mesh"] = os.path.normpath(os.path.join(base, spec["target"]["mesh"]))
    spec["source"] = {"mesh": os.path.abspath(mesh), "units": 1, "up": "y"}
    out = os.path.join(work, "pair_spec_template_source.yaml")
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
    out, work, log = fresh_output(out_root, name)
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
        elif m["procedural"] == "ride":
            # The ride on the source bike; the balls of the feet's targets on both bikes.
            cmd = [pre, "template", "ride-motion", "--out", motion, "--feet",
                   os.path.join(work, "source_feet.csv")] + template_args(sc["source"])[1:]
            run([pre, "template", "ride-motion", "--out", os.path.join(work, "target_ride.bvh"), "--feet",
                 os.path.join(work, "target_feet.csv")] + template_args(sc["target"])[1:] +
                [a for k, v in params.items() for a in ("--" + k.replace("_", "-"), str(v))], log)
        else:
            raise ValueError(f"unknown procedural motion '{m['procedural']}' (sit, grasp or ride)")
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
    if pair_spec_path and src_spec and "template" in src_spec:
        # A template source onto a raw target: the template is made here and put in a copy of
        # the pair spec as its source mesh (metres, +Y up, as the template writes it).
        tmpl_mesh = os.path.join(work, "source_template.obj")
        run([tool("hoi-preprocess"), "template"] + template_args(src_spec) + ["--out", tmpl_mesh], log)
        pair_spec_path = pair_spec_with_source(pair_spec_path, tmpl_mesh, work)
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
             "--keep-intermediate", keep, "--allow-folds", "--allow-unfaithful"], log)
        src_mesh, tgt_mesh = os.path.join(keep, "I1.obj"), os.path.join(keep, "I2.obj")
        with open(report) as fh:
            rep = json.load(fh)
        info["map"] = dict(rep.get("map", {}))
        info["map"]["fold_free"] = rep.get("fold_free")
        info["map"]["faithful"] = rep.get("faithful")
        info["map"]["unfaithful"] = rep.get("unfaithful", "")
        info["pair_report"] = {k: rep.get(k) for k in ("timings", "unfixable_inverted_tets", "correspond")}
    else:
        src_mesh, tgt_mesh = os.path.join(work, "source.obj"), os.path.join(work, "target.obj")
        lm = lambda side: ["--landmarks", os.path.join(work, f"{side}_landmarks.json")] if kind == "bike" else []
        run([pre, "template"] + template_args(src_spec) + ["--out", src_mesh] + lm("source"), log)
        run([pre, "template"] + template_args(sc["target"]) + ["--out", tgt_mesh] + lm("target"), log)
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
    extra = {}
    if kind == "bike":
        extra = derive_bike_metrics(results, work)
    elif kind == "glass":
        # Judged on the raw vessels: the imported meshes of a pair, the templates themselves.
        raw = ((os.path.join(keep, "source_imported.obj"), os.path.join(keep, "target_imported.obj"))
               if pair_spec_path else (src_mesh, tgt_mesh))
        extra = derive_hand_metrics(results, work, log, raw[0], raw[1], float(sc.get("contact_distance", 0.01)))
    if extra:
        for k, v in extra.items():
            if isinstance(v, dict) and isinstance(derived.get(k), dict):
                derived[k].update(v)
            else:
                derived[k] = v
    info["derived"] = derived
    plots = make_plots(results, info, out)
    keys = render_key_frames(results, info, (src_v, src_f), (tgt_v, tgt_f), out, sc.get("key_frames"), sc.get("view"),
                             window)
    summary = {**info, "methods": {k: v["metrics"] for k, v in results.items()}}
    with open(os.path.join(out, "metrics.json"), "w") as fh:
        json.dump(summary, fh, indent=2, default=float)
    write_report(sc, summary, plots, keys, out)
    return summary
