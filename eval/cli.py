"""The evaluation's command line; run it through scripts/eval.sh (or python3 -m eval).

  python3 -m eval run SCENARIO.yaml [...]   one or more scenarios -> eval/<name>/
  python3 -m eval all                       every eval/scenarios/*.yaml, then eval/index.md
  python3 -m eval seats [--seats chairA,chairD,...] [--clip C.bvh] [--name N]
                                            the seat matrix: a real sit on each real seat,
                                            retargeted onto every other (eval/seats.py)
  python3 -m eval groundtruth --clip-a A.bvh --seat-a H --clip-b B.bvh --seat-b H [--name N]
                                            retarget A's sit from seat height H_a onto H_b and
                                            compare with B's real sit at H_b (seated phase)
"""
import argparse
import json
import os
import sys
import time

from . import scenarios
from .common import METHODS, REPO, Skip
from .groundtruth import GATES, groundtruth, groundtruth_defaults
from .report import fmt, write_index
from .scenarios import run_scenario
from .seats import CRITERIA, SEATS, seat_matrix


def main():
    ap = argparse.ArgumentParser(prog="python3 -m eval", description=__doc__ + "\n" + scenarios.__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(REPO, "eval"), help="output root (default eval/)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("scenarios", nargs="+")
    a = sub.add_parser("all")
    a.add_argument("--scenarios", default=os.path.join(REPO, "eval", "scenarios"))
    a.add_argument("--no-groundtruth", action="store_true")
    m = sub.add_parser("seats")
    m.add_argument("--seats", default=",".join(SEATS), help="comma-separated (default all: %(default)s)")
    m.add_argument("--clip", default="", help="BVH of a person sitting down (default CMU 143_18 in $HOI_DATA)")
    m.add_argument("--name", default="seats")
    m.add_argument("--gate", default="map,hips,inside,feet",
                   help="criteria that set the exit code (all are measured and reported; default %(default)s)")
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
    g.add_argument("--gate", default="",
                   help="comma-separated gates that set the exit code (hips,torso,head,ankles,inside; default none)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.cmd == "seats":
        try:
            rows = seat_matrix(args)
        except Skip as e:
            print(f"skip: {e}")
            return 0
        gate = [c.strip() for c in args.gate.split(",") if c.strip()]
        unknown = [c for c in gate if c not in CRITERIA]
        if unknown:
            print(f"eval seats: unknown criteria {unknown} (known: {', '.join(CRITERIA)})", file=sys.stderr)
            return 2
        passed = [r for r in rows if r["passed"]]
        failed = [r for r in rows if not all(r["criteria"][c] for c in gate)]
        print(f"report: {os.path.join(args.out, args.name, 'report.md')}; {len(passed)} of {len(rows)} pairs meet every "
              f"criterion; {len(rows) - len(failed)} meet the gate ({', '.join(gate)})")
        for r in failed:
            print(f"  gate not met: {r['source']} -> {r['target']}: "
                  + ", ".join(c for c in gate if not r["criteria"][c]), file=sys.stderr)
        return 1 if failed else 0
    if args.cmd == "groundtruth":
        try:
            res = groundtruth(args)
        except Skip as e:
            print(f"skip: {e}")
            return 0
        except (ValueError, RuntimeError) as e:
            print(f"eval groundtruth: {e}", file=sys.stderr)
            return 1
        print(json.dumps(res["error_vs_real_b"]["ours"], indent=1))
        print(f"report: {os.path.join(args.out, args.name, 'report.md')}")
        gate = [c.strip() for c in args.gate.split(",") if c.strip()]
        unknown = [c for c in gate if c not in GATES]
        if unknown:
            print(f"eval groundtruth: unknown gates {unknown} (known: {', '.join(GATES)})", file=sys.stderr)
            return 2
        for k in GATES:
            e, bound = res["gates"]["errors"]["ours"][k], GATES[k][1]
            print(f"  {k}: ours {e:+.4f} (bound {bound}){'' if res['gates']['passed'][k] else '  NOT MET'}"
                  f"{' [gated]' if k in gate else ''}")
        failed = [k for k in gate if not res["gates"]["passed"][k]]
        if failed:
            print(f"eval groundtruth: gates not met: {', '.join(failed)}", file=sys.stderr)
            return 1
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
