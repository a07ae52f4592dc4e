#!/usr/bin/python3
"""Unit tests of the measures the eval/ package computes itself (seated phase, seat placement
under a sitter, the seat frame, hip and knee angles), on synthetic joints with known answers.
ctest eval_python_unit."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from eval import common, groundtruth, metrics, scenarios  # noqa: E402


class FakePositions:
    """The part of eval.readers.Positions the measures use: role -> frames x 3 arrays."""

    def __init__(self, roles):
        self._roles = {k: np.asarray(v, dtype=float) for k, v in roles.items()}
        self.role_to_joint = {k: i for i, k in enumerate(roles)}

    def role(self, which, name):
        return self._roles[name]


def sitter(n, seated, hips_y, yaw_deg, seat_xz, stand_y=0.9):
    """A sitter whose hip joints are at hips_y during `seated` frames (stand_y elsewhere), the
    pelvis facing yaw_deg (the hips' left-right axis turned with it), centred on seat_xz."""
    yaw = math.radians(yaw_deg)
    fwd = np.array([math.sin(yaw), 0.0, math.cos(yaw)])
    left = np.cross([0.0, 1.0, 0.0], fwd)  # +X when facing +Z
    y = np.full(n, stand_y)
    y[seated] = hips_y
    centre = np.stack([np.full(n, seat_xz[0]), y, np.full(n, seat_xz[1])], axis=1)
    return {
        "pelvis": centre + [0, 0.07, 0],
        "left_hip": centre + 0.09 * left,
        "right_hip": centre - 0.09 * left,
    }, fwd


class SeatedPhase(unittest.TestCase):
    def test_longest_low_run_skipping_the_t_pose(self):
        y = np.array([0.2] + [0.9] * 5 + [0.5] * 10 + [0.9] * 3 + [0.51] * 4 + [0.9] * 2)
        mask = metrics.seated_phase(y)
        self.assertEqual(mask.sum(), 10)
        self.assertEqual(int(np.argmax(mask)), 6)

    def test_tolerance(self):
        y = np.array([0.9, 0.9, 0.60, 0.52, 0.50, 0.51, 0.54, 0.9])
        self.assertEqual(list(np.nonzero(metrics.seated_phase(y, tolerance_m=0.03))[0]), [3, 4, 5])


class SeatPlacement(unittest.TestCase):
    def test_chair_under_the_hips_facing_the_pelvis(self):
        for yaw in (0.0, 90.0, -95.7, 180.0):
            roles, fwd = sitter(40, slice(10, 30), 0.52, yaw, (1.0, -2.0))
            x, z, got_yaw, seat, mask = metrics.derive_seat_placement(FakePositions(roles))
            self.assertEqual(mask.sum(), 20)
            self.assertAlmostEqual(seat, 0.52 - common.HIP_ABOVE_SEAT_M, places=9)
            d = (got_yaw - yaw + 180.0) % 360.0 - 180.0
            self.assertAlmostEqual(d, 0.0, places=6)
            # The seat centre lies in front of the hips by HIP_BEHIND_SEAT_CENTRE_M.
            expected = np.array([1.0, -2.0]) + common.HIP_BEHIND_SEAT_CENTRE_M * fwd[[0, 2]]
            self.assertAlmostEqual(x, expected[0], places=9)
            self.assertAlmostEqual(z, expected[1], places=9)
            # In that seat's frame the hips are 2 cm behind the centre, HIP_ABOVE_SEAT_M up.
            hips = 0.5 * (roles["left_hip"] + roles["right_hip"])[mask]
            local = groundtruth.seat_frame(hips, (x, z), got_yaw, seat)
            np.testing.assert_allclose(local[:, 0], 0.0, atol=1e-9)
            np.testing.assert_allclose(local[:, 1], common.HIP_ABOVE_SEAT_M, atol=1e-9)
            np.testing.assert_allclose(local[:, 2], -common.HIP_BEHIND_SEAT_CENTRE_M, atol=1e-9)


class PlacementOnARaisedFloor(unittest.TestCase):
    def test_floor_and_seat_centre_offset(self):
        # The same sitter in a clip whose floor is at y = -0.95: the seat height is measured from
        # that floor; a raw seat whose centre lies 0.06 m in front of its origin puts the origin
        # 0.06 m further back.
        roles, fwd = sitter(40, slice(10, 30), 0.52 - 0.95, 30.0, (0.5, 0.5))
        x0, z0, _, seat0, _ = metrics.derive_seat_placement(FakePositions(roles), floor_y=-0.95)
        self.assertAlmostEqual(seat0, 0.52 - common.HIP_ABOVE_SEAT_M, places=9)
        x1, z1, _, seat1, _ = metrics.derive_seat_placement(FakePositions(roles), floor_y=-0.95, seat_centre_z=0.06)
        self.assertAlmostEqual(seat1, seat0, places=12)
        np.testing.assert_allclose([x0 - x1, z0 - z1], 0.06 * fwd[[0, 2]], atol=1e-12)

    def test_floor_auto_is_a_low_percentile_of_the_lowest_joint(self):
        rng = np.random.default_rng(7)
        person = rng.uniform(0.0, 1.0, size=(200, 5, 3))
        person[:, 0, 1] = -0.95                 # a foot on the floor in every frame ...
        person[150:, :, 1] += 1.5               # ... except while climbing (25% of the frames)
        person[3, 0, 1] = -1.3                  # one toe glitch below the floor
        pos = type("P", (), {"person": person})()
        self.assertAlmostEqual(metrics.floor_height_auto(pos), -0.95, places=9)


class WindowedPhase(unittest.TestCase):
    def test_lowest_phase_outside_the_window_is_ignored(self):
        y = np.array([0.2] + [0.9] * 4 + [0.78] * 6 + [0.9] * 2 + [0.05] * 5)
        self.assertEqual(int(np.argmax(metrics.seated_phase(y))), 13)
        w = metrics.parse_window("1:13", len(y))
        mask = metrics.windowed_seated_phase(y, w)
        self.assertEqual(list(np.nonzero(mask)[0]), list(range(5, 11)))


class SurfaceBelow(unittest.TestCase):
    def test_highest_face_below_each_point_invariant_under_xz_motion(self):
        # Two horizontal squares (1 x 1 m) at y = 0.2 and y = 0.45, and a point above, between
        # and beside them.
        v = np.array([[0, 0.2, 0], [1, 0.2, 0], [1, 0.2, 1], [0, 0.2, 1],
                      [0, 0.45, 0], [1, 0.45, 0], [1, 0.45, 1], [0, 0.45, 1]], dtype=float)
        f = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
        pts = np.array([[0.3, 0.6, 0.4], [0.7, 0.3, 0.2], [0.5, 0.1, 0.5], [2.0, 0.6, 0.5]])
        rng = np.random.default_rng(3)
        for _ in range(5):
            yaw = rng.uniform(-math.pi, math.pi)
            t = np.array([rng.uniform(-2, 2), 0.0, rng.uniform(-2, 2)])
            r = np.array([[math.cos(yaw), 0, math.sin(yaw)], [0, 1, 0], [-math.sin(yaw), 0, math.cos(yaw)]])
            got = metrics.surface_below((v @ r.T + t, f), pts @ r.T + t)
            np.testing.assert_allclose(got[:3], [0.45, 0.2, np.nan], atol=1e-12)
            self.assertTrue(np.isnan(got[3]))


class ScaledPairSpec(unittest.TestCase):
    def test_units_translation_and_landmarks_scale(self):
        import tempfile
        import yaml
        with tempfile.TemporaryDirectory() as d:
            spec = os.path.join(d, "p.yaml")
            with open(spec, "w") as fh:
                yaml.safe_dump({"version": 1, "source": {"mesh": "a.obj", "units": 2.0,
                                                         "placement": {"center": True, "translation": [0.1, 0, -0.2]}},
                                "target": {"mesh": "sub/b.obj"}, "floor": True,
                                "landmarks": [{"name": "k", "source": [1, 2, 3], "target": [1, 1, 1]}]}, fh)
            out = scenarios.scaled_pair_spec(spec, 0.5, d)
            with open(out) as fh:
                got = yaml.safe_load(fh)
        self.assertAlmostEqual(got["source"]["units"], 1.0)
        np.testing.assert_allclose(got["source"]["placement"]["translation"], [0.05, 0, -0.1])
        np.testing.assert_allclose(got["landmarks"][0]["source"], [0.5, 1, 1.5])
        np.testing.assert_allclose(got["landmarks"][0]["target"], [1, 1, 1])
        self.assertEqual(got["source"]["mesh"], os.path.join(d, "a.obj"))
        self.assertEqual(got["target"]["mesh"], os.path.join(d, "sub", "b.obj"))


class JointAngles(unittest.TestCase):
    def test_right_angles_and_straight_legs(self):
        n = 2
        # Frame 0: seated at right angles (trunk up, thigh forward, shank down);
        # frame 1: standing straight.
        pelvis = np.array([[0, 0.5, 0], [0, 1.0, 0]])
        neck = pelvis + [0, 0.5, 0]
        hip = pelvis + [0.1, -0.05, 0]
        knee = np.array([hip[0] + [0, 0, 0.45], hip[1] + [0, -0.45, 0]])
        ankle = np.array([knee[0] + [0, -0.4, 0], knee[1] + [0, -0.4, 0]])
        roles = {"pelvis": pelvis, "neck": neck, "left_hip": hip, "left_knee": knee, "left_ankle": ankle}
        hip_flex, knee_flex = groundtruth.joint_angles(FakePositions(roles), "person", "left")
        self.assertEqual(len(hip_flex), n)
        self.assertAlmostEqual(hip_flex[0], 90.0, places=6)
        self.assertAlmostEqual(knee_flex[0], 90.0, places=6)
        self.assertAlmostEqual(hip_flex[1], 0.0, places=6)
        self.assertAlmostEqual(knee_flex[1], 0.0, places=6)


class BikeMetrics(unittest.TestCase):
    def test_hands_feet_and_hips_against_the_target_bike(self):
        import json
        import tempfile

        class Pos:
            def __init__(self, person, avatar):
                self.person_roles, self.avatar_roles = person, avatar
                self.frames = np.arange(len(person["left_hip"]))
                self.role_to_joint = {k: i for i, k in enumerate(person)}

            def role(self, which, name):
                return np.asarray((self.person_roles if which == "person" else self.avatar_roles)[name], float)

        n = 4
        with tempfile.TemporaryDirectory() as work:
            src = {"saddle_top": [0, 0.86, -0.09], "left_grip": [0.29, 0.94, 0.45], "right_grip": [-0.29, 0.94, 0.45]}
            tgt = {"saddle_top": [0, 0.90, -0.09], "left_grip": [0.35, 0.89, 0.45], "right_grip": [-0.35, 0.89, 0.45]}
            for side, lm in (("source", src), ("target", tgt)):
                with open(os.path.join(work, f"{side}_landmarks.json"), "w") as fh:
                    json.dump(lm, fh)
            feet_src = np.array([[0.17, 0.3 + 0.01 * f, 0.1, -0.17, 0.2, -0.1] for f in range(n)])
            feet_tgt = feet_src + [0, 0.02, 0, 0, 0.02, 0]
            for side, arr in (("source", feet_src), ("target", feet_tgt)):
                with open(os.path.join(work, f"{side}_feet.csv"), "w") as fh:
                    fh.write("frame,left_x,left_y,left_z,right_x,right_y,right_z\n")
                    for f in range(n):
                        fh.write(",".join([str(f)] + [repr(x) for x in arr[f]]) + "\n")
            off = np.array([0, 0.03, -0.05])
            rep = lambda v: np.tile(np.asarray(v, float), (n, 1))
            person = {"left_hip": rep([0.09, 0.95, -0.07]), "right_hip": rep([-0.09, 0.95, -0.07]),
                      "left_wrist": rep(np.array(src["left_grip"]) + off),
                      "right_wrist": rep(np.array(src["right_grip"]) + off),
                      "left_foot": feet_src[:, 0:3], "right_foot": feet_src[:, 3:6]}
            avatar = {"left_hip": rep([0.09, 0.995, -0.07]), "right_hip": rep([-0.09, 0.995, -0.07]),
                      "left_wrist": rep(np.array(tgt["left_grip"]) + 1.2 * off),
                      "right_wrist": rep(np.array(tgt["right_grip"]) + off),
                      "left_foot": feet_tgt[:, 0:3] + [0.01, 0, 0], "right_foot": feet_tgt[:, 3:6]}
            d = metrics.derive_bike_metrics({"ours": {"positions": Pos(person, avatar)}}, work)
        self.assertAlmostEqual(d["person_hips_above_saddle_m"], 0.09, places=9)
        self.assertAlmostEqual(d["person_feet_error_cm"], 0.0, places=9)
        e = d["ours"]
        self.assertAlmostEqual(e["hips_above_saddle_error_max_cm"], 0.5, places=6)
        self.assertAlmostEqual(e["hands_on_grips_error_cm"], 100 * 0.2 * np.linalg.norm(off), places=6)
        self.assertAlmostEqual(e["feet_on_pedals_error_max_cm"], 1.0, places=6)


if __name__ == "__main__":
    unittest.main()
