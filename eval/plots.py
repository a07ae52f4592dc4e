"""The pictures: per-frame plots of each method and key frames drawn with matplotlib's 3-D axes
(headless, Agg)."""
import os

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from .common import METHOD_COLOR, METHOD_LABEL, METHODS  # noqa: E402
from .metrics import windowed_seated_phase  # noqa: E402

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


def plot_pelvis_vs_real(runs, a, b, out):
    """pelvis_vs_real.png: the pelvis height over time of A retargeted onto seat B by each method
    (`runs`: method -> Positions) against the real B, time from each clip's seated phase start
    (`a`, `b`: the clips' dicts, with "mask" and, for B, "pos" and "seat_m")."""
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
