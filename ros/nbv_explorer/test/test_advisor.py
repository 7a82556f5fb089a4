#!/usr/bin/env python3
"""Advisor mode over ROS: the test is the user's motion stack. nbv_sim (the simulator behind the
topics) and nbv_explorer run on a private roscore; the test calls ~capture, asks ~next_best_view,
moves nbv_sim's arm to the best candidate's joints itself (a JointTrajectory on
arm_controller/command, timed within the URDF velocity limits), and captures again, until
next_best_view says done. The map must come within 2 points of the CLI's autonomous run of the
same scene, config and seed, with 0 ground-truth collisions."""

import json
import os
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rosharness import Harness, cli_reference, run_unittests, small_scene  # noqa: E402

H = Harness("advisor")

import rospy  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import UInt32  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from nbv_explorer.srv import Capture, NextBestView  # noqa: E402

NODE = os.environ["NBV_EXPLORER_BIN"]
NBV = os.environ["NBV_BIN"]
SMALL = small_scene()
SCENE, CONFIG = SMALL["scene"], SMALL["config"]
SPEED_RAD_S = 0.5  # the motion stack's own joint speed, under every UR10e limit
MAX_VIEWS = 25


class Advisor(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("nbv_advisor_test", anonymous=True, disable_signals=True)
        cls.cli = cli_reference(H, SCENE, CONFIG)
        H.start("sim", ["roslaunch", "--disable-title", "nbv_sim", "sim.launch", "scene:=" + SCENE,
                        "config_file:=" + CONFIG])
        params = {"config_file": CONFIG, "exploration_volume/min": SMALL["volume_min"],
                  "exploration_volume/max": SMALL["volume_max"],
                  "tf_timeout": 0.5, "cloud_timeout": 2.0, "capture_while_moving": True,
                  "run_dir": os.path.join(H.tmp, "runs")}
        for k, v in params.items():
            rospy.set_param("/nbv_explorer/" + k, v)
        H.start("explorer", [NODE])
        for name in ("/nbv_explorer/capture", "/nbv_explorer/next_best_view"):
            try:
                rospy.wait_for_service(name, timeout=60)
            except rospy.ROSException:
                raise AssertionError("no %s:\n%s" % (name, H.tail("explorer")))
        cls.capture = rospy.ServiceProxy("/nbv_explorer/capture", Capture)
        cls.nbv = rospy.ServiceProxy("/nbv_explorer/next_best_view", NextBestView)
        cls.command = rospy.Publisher("/arm_controller/command", JointTrajectory, queue_size=1)
        cls.js = None
        rospy.Subscriber("/joint_states", JointState, lambda m: setattr(cls, "js", m))
        cls.collisions = []
        rospy.Subscriber("/nbv_sim/collisions", UInt32, lambda m: cls.collisions.append(m.data))
        end = time.time() + 30
        while (cls.js is None or cls.command.get_num_connections() == 0) and time.time() < end:
            time.sleep(0.1)
        assert cls.js is not None, "no joint_states from nbv_sim:\n" + H.tail("sim")

    def move_to(self, names, goal):
        """The motion stack: one straight joint segment at SPEED_RAD_S, then wait for arrival."""
        now = dict(zip(self.js.name, self.js.position))
        start = [now[n] for n in names]
        duration = max(abs(g - s) for g, s in zip(goal, start)) / SPEED_RAD_S + 0.2
        t = JointTrajectory(joint_names=names)
        t.points = [JointTrajectoryPoint(positions=start, time_from_start=rospy.Duration(0.0)),
                    JointTrajectoryPoint(positions=goal, time_from_start=rospy.Duration(duration))]
        self.command.publish(t)
        end = time.time() + duration + 10
        while time.time() < end:
            now = dict(zip(self.js.name, self.js.position))
            if max(abs(now[n] - g) for n, g in zip(names, goal)) < 0.005:
                return
            time.sleep(0.02)
        self.fail("the arm did not reach the goal:\n" + H.tail("sim"))

    def test_advised_exploration_matches_the_autonomous_cli_run(self):
        first = self.capture(0.0)
        self.assertTrue(first.ok, first.message)
        self.assertGreater(first.revealed_voxels, 0)
        views, distance, known = 0, 0.0, first.known_fraction
        for views in range(1, MAX_VIEWS + 1):
            advice = self.nbv(1)
            self.assertTrue(advice.ok, advice.message)
            if advice.done:
                break
            n = len(advice.joint_names)
            self.move_to(list(advice.joint_names), list(advice.joint_positions[:n]))
            got = self.capture(0.0)
            self.assertTrue(got.ok, got.message)
            distance += got.pose_distance_m
            known = got.known_fraction
        else:
            self.fail("next_best_view never said done in %d views" % MAX_VIEWS)
        print("advisor: %d views, %.2f m, known %.4f; CLI autonomous: %d views, %.2f m, known %.4f"
              % (views - 1, distance, known, self.cli["views"], self.cli["pose_distance_m"],
                 self.cli["known_fraction"]))
        self.assertLessEqual(abs(known - self.cli["known_fraction"]), 0.02,
                             "advisor %.4f vs CLI %.4f" % (known, self.cli["known_fraction"]))
        time.sleep(0.5)
        self.assertTrue(self.collisions and self.collisions[-1] == 0, "collisions: %s" % self.collisions[-1:])

    def test_capture_refuses_a_bad_settle_time(self):
        got = self.capture(float("nan"))
        self.assertFalse(got.ok)
        self.assertIn("settle_s", got.message)


if __name__ == "__main__":
    run_unittests(H)
