"""What every part of the evaluation shares: where the repository, the real data and the hoi
binaries are, running a tool with its command line logged, the methods compared and the seat
geometry constants of the procedural sit-down."""
import os
import shutil
import subprocess
import time

# The repository root (this package is its eval/ folder).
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
        raise SystemExit(f"eval: {path} not found; build it (scripts/eval.sh builds it) or set HOI_BIN")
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


def fresh_output(out_root, name):
    """An empty `out_root/name/` (a previous run's removed) with its `work/`; returns (out, work,
    commands.log path)."""
    out = os.path.join(out_root, name)
    if os.path.isdir(out):
        shutil.rmtree(out)
    work = os.path.join(out, "work")
    os.makedirs(work)
    return out, work, os.path.join(out, "commands.log")


def expand(path, base):
    path = path.replace("$HOI_DATA", data_dir())
    return path if os.path.isabs(path) else os.path.normpath(os.path.join(base, path))
