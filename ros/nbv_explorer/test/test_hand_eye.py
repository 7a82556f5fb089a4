#!/usr/bin/env python3
"""nbv_explorer's hand-eye check on its own private roscore: when the robot is first placed, the
node compares tf's tip_link -> ~camera_frame with the robot file's hand-eye transform (T_F_C,
robots/ur10e.yaml's camera_mount). A static tf that differs gets an error naming both transforms;
one that agrees gets none (and the line saying the check ran). Every process it starts is
stopped when it ends (rosharness)."""

import math
import os
import re
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rosharness import Harness, run_unittests  # noqa: E402

H = Harness("hand_eye")

import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import TransformStamped  # noqa: E402

from nbv_explorer.srv import NextBestView  # noqa: E402

SRC = os.environ["NBV_DATA_DIR"]
NODE = os.environ["NBV_EXPLORER_BIN"]
CONFIG = os.path.join(SRC, "tests/data/config_fast.yaml")
ROBOT = os.path.join(SRC, "robots/ur10e.yaml")
# robots/ur10e.yaml's camera_mount, as describeTransform writes it (a zero angle may print as -0.00).
FILE_TEXT = r"position \[0\.0000, 0\.0000, 0\.0700\] m, rpy_deg \[-?0\.00, -?0\.00, -?0\.00\]"
# A mount 2 cm off in y and 2 cm further out, turned 5 degrees about the optical axis.
OFF_XYZ, OFF_YAW_DEG = (0.0, 0.02, 0.09), 5.0
OFF_TEXT = r"position \[0\.0000, 0\.0200, 0\.0900\] m, rpy_deg \[-?0\.00, -?0\.00, 5\.00\]"


def transform(parent, child, xyz, yaw_deg=0.0):
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id, t.child_frame_id = parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
    h = math.radians(yaw_deg) / 2
    t.transform.rotation.z, t.transform.rotation.w = math.sin(h), math.cos(h)
    return t


def start_node(name, camera_frame):
    params = {"config_file": CONFIG, "robot_file": ROBOT, "exploration_volume/min": [0.7, -0.4, 0.4],
              "exploration_volume/max": [1.3, 0.4, 0.9], "camera_frame": camera_frame, "robot_tf_timeout": 5.0,
              "joint_states_timeout": 0.5, "cloud_timeout": 0.5, "run_dir": os.path.join(H.tmp, name)}
    for k, v in params.items():
        rospy.set_param("/%s/%s" % (name, k), v)
    H.start(name, [NODE, "__name:=" + name])
    # The robot is placed (and the check made) on the first request that needs it.
    H.proxy("/%s/next_best_view" % name, NextBestView)(3, False)


def log_lines(name, what, timeout=10):
    """The node's log lines holding `what`, once some appear or the wait ends (rosconsole may
    flush after the service has answered)."""
    end = time.time() + H.within(timeout, "reading %s's log" % name)
    while True:
        lines = [l for l in H.tail(name, 400).splitlines() if what in l]
        if lines or time.time() > end:
            return lines
        time.sleep(0.1)


class HandEyeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("nbv_hand_eye_test", anonymous=True, disable_signals=True)
        cls.static = tf2_ros.StaticTransformBroadcaster()
        cls.static.sendTransform([transform("world", "base_link", (0, 0, 0)),
                                  transform("tool0", "camera_off", OFF_XYZ, OFF_YAW_DEG),
                                  transform("tool0", "camera_agrees", (0.0, 0.0, 0.07))])

    def test_a_differing_tf_is_an_error_naming_both(self):
        start_node("nbv_he_off", "camera_off")
        errors = log_lines("nbv_he_off", "hand-eye transforms")
        self.assertEqual(len(errors), 1, H.tail("nbv_he_off"))
        e = errors[0]
        self.assertIn("ERROR", e)
        self.assertRegex(e, re.escape(ROBOT) + r" \(" + FILE_TEXT + r"\) and tf tool0 -> camera_off \(" + OFF_TEXT + r"\)")
        # |(0, 0.02, 0.02)| = 0.0283 m, and the 5 degrees.
        self.assertIn("differ by 0.0283 m and 5.00 deg", e)
        self.assertIn("fix the robot file or the tf tree", e)
        self.assertFalse(log_lines("nbv_he_off", "agrees with tf", timeout=0.5))

    def test_b_agreeing_tf_is_no_error(self):
        start_node("nbv_he_agrees", "camera_agrees")
        said = log_lines("nbv_he_agrees", "agrees with tf tool0 -> camera_agrees")
        self.assertEqual(len(said), 1, H.tail("nbv_he_agrees"))
        self.assertFalse(log_lines("nbv_he_agrees", "hand-eye transforms", timeout=0.5), H.tail("nbv_he_agrees"))
        self.assertFalse(log_lines("nbv_he_agrees", "cannot check the hand-eye", timeout=0.5))


if __name__ == "__main__":
    run_unittests(H)
