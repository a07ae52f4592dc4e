#!/usr/bin/python3
"""Unit tests of the measures scripts/hoi_eval.py computes itself (seated phase, seat placement
under a sitter, the seat frame, hip and knee angles), on synthetic joints with known answers.
ctest eval_python_unit."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hoi_eval  # noqa: E402


class FakePositions:
    """The part of hoi_eval.Positions the measures use: role -> frames x 3 arrays."""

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
        mask = hoi_eval.seated_phase(y)
        self.assertEqual(mask.sum(), 10)
        self.assertEqual(int(np.argmax(mask)), 6)

    def test_tolerance(self):
        y = np.array([0.9, 0.9, 0.60, 0.52, 0.50, 0.51, 0.54, 0.9])
        self.assertEqual(list(np.nonzero(hoi_eval.seated_phase(y, tolerance_m=0.03))[0]), [3, 4, 5])


class SeatPlacement(unittest.TestCase):
    def test_chair_under_the_hips_facing_the_pelvis(self):
        for yaw in (0.0, 90.0, -95.7, 180.0):
            roles, fwd = sitter(40, slice(10, 30), 0.52, yaw, (1.0, -2.0))
            x, z, got_yaw, seat, mask = hoi_eval.derive_seat_placement(FakePositions(roles))
            self.assertEqual(mask.sum(), 20)
            self.assertAlmostEqual(seat, 0.52 - hoi_eval.HIP_ABOVE_SEAT_M, places=9)
            d = (got_yaw - yaw + 180.0) % 360.0 - 180.0
            self.assertAlmostEqual(d, 0.0, places=6)
            # The seat centre lies in front of the hips by HIP_BEHIND_SEAT_CENTRE_M.
            expected = np.array([1.0, -2.0]) + hoi_eval.HIP_BEHIND_SEAT_CENTRE_M * fwd[[0, 2]]
            self.assertAlmostEqual(x, expected[0], places=9)
            self.assertAlmostEqual(z, expected[1], places=9)
            # In that seat's frame the hips are 2 cm behind the centre, HIP_ABOVE_SEAT_M up.
            hips = 0.5 * (roles["left_hip"] + roles["right_hip"])[mask]
            local = hoi_eval.seat_frame(hips, (x, z), got_yaw, seat)
            np.testing.assert_allclose(local[:, 0], 0.0, atol=1e-9)
            np.testing.assert_allclose(local[:, 1], hoi_eval.HIP_ABOVE_SEAT_M, atol=1e-9)
            np.testing.assert_allclose(local[:, 2], -hoi_eval.HIP_BEHIND_SEAT_CENTRE_M, atol=1e-9)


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
        hip_flex, knee_flex = hoi_eval.joint_angles(FakePositions(roles), "person", "left")
        self.assertEqual(len(hip_flex), n)
        self.assertAlmostEqual(hip_flex[0], 90.0, places=6)
        self.assertAlmostEqual(knee_flex[0], 90.0, places=6)
        self.assertAlmostEqual(hip_flex[1], 0.0, places=6)
        self.assertAlmostEqual(knee_flex[1], 0.0, places=6)


if __name__ == "__main__":
    unittest.main()
