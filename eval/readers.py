"""Readers of the files the hoi tools write: OBJ meshes (hoi-preprocess), the per-frame CSV and
the joint positions CSV (hoi-retarget --frames, --positions)."""
import numpy as np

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
