#!/usr/bin/env python3
"""Advisor mode over ROS: the test is the user's motion stack. nbv_sim (the simulator behind the
topics) and nbv_explorer run on a private roscore; the test calls ~capture, asks ~next_best_view
for the ranked views and the planned path (plan_path), checks that path (from the arm's joints to
the planned candidate's, at rest at both ends, within the node's scaled velocity and acceleration
limits), executes it on nbv_sim's arm_controller/command, and captures again, until
next_best_view says done. The map must come within 2 points of the CLI's autonomous run of the
same scene, config and seed, with 0 ground-truth collisions along the executed paths."""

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
from trajectory_msgs.msg import JointTrajectory  # noqa: E402

from nbv_explorer.srv import Capture, NextBestView  # noqa: E402

NODE = os.environ["NBV_EXPLORER_BIN"]
NBV = os.environ["NBV_BIN"]
SMALL = small_scene()
SCENE, CONFIG = SMALL["scene"], SMALL["config"]
MAX_VIEWS = 25
# The node's default scales (ArmParams) of robots/ur10e.yaml's 5 rad/s^2 and the URDF's velocities.
VELOCITY_SCALE = ACCELERATION_SCALE = 0.5
ACC_LIMIT = 5.0
VEL_LIMIT = [2.0944, 2.0944, 3.1416, 3.1416, 3.1416, 3.1416]
FIGURES = {"paths": 0, "max_acc_ratio": 0.0, "max_vel_ratio": 0.0}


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
                H.wait_for_service(name, 60)
            except rospy.ROSException:
                raise AssertionError("no %s:\n%s" % (name, H.tail("explorer")))
        cls.capture = H.proxy("/nbv_explorer/capture", Capture)
        cls.nbv = H.proxy("/nbv_explorer/next_best_view", NextBestView)
        cls.command = rospy.Publisher("/arm_controller/command", JointTrajectory, queue_size=1)
        cls.js = None
        rospy.Subscriber("/joint_states", JointState, lambda m: setattr(cls, "js", m))
        cls.collisions = []
        rospy.Subscriber("/nbv_sim/collisions", UInt32, lambda m: cls.collisions.append(m.data))
        end = time.time() + H.within(30)
        while (cls.js is None or cls.command.get_num_connections() == 0) and time.time() < end:
            time.sleep(0.1)
        assert cls.js is not None, "no joint_states from nbv_sim:\n" + H.tail("sim")

    def check_path(self, advice):
        """~next_best_view's planned path: from where the arm is (at t = 0), at rest at both ends,
        strictly increasing in time, within the scaled limits (where it ends: after the capture)."""
        names, n = list(advice.joint_names), len(advice.joint_names)
        path = advice.path
        self.assertGreaterEqual(advice.path_candidate, 0, advice.message)
        self.assertLess(advice.path_candidate, len(advice.poses))
        self.assertEqual(list(path.joint_names), names)
        self.assertGreaterEqual(len(path.points), 2)
        now = dict(zip(self.js.name, self.js.position))
        for j, name in enumerate(names):
            self.assertAlmostEqual(path.points[0].positions[j], now[name], delta=1e-3)
        self.assertEqual(path.points[0].time_from_start.to_sec(), 0)
        for end in (path.points[0], path.points[-1]):
            self.assertTrue(all(abs(v) < 1e-9 for v in end.velocities + end.accelerations), "not at rest at an end")
        for a, b in zip(path.points, path.points[1:]):
            self.assertGreater(b.time_from_start.to_sec(), a.time_from_start.to_sec())
        for p in path.points:
            for j in range(n):
                acc = abs(p.accelerations[j]) / (ACC_LIMIT * ACCELERATION_SCALE)
                vel = abs(p.velocities[j]) / (VEL_LIMIT[j] * VELOCITY_SCALE)
                FIGURES["max_acc_ratio"] = max(FIGURES["max_acc_ratio"], acc)
                FIGURES["max_vel_ratio"] = max(FIGURES["max_vel_ratio"], vel)
                self.assertLessEqual(acc, 1 + 1e-6, "joint %s acceleration over the limit" % names[j])
                self.assertLessEqual(vel, 1 + 1e-6, "joint %s velocity over the limit" % names[j])
        FIGURES["paths"] += 1

    def execute(self, path):
        """The motion stack runs the planned trajectory as sent, then waits for arrival."""
        self.command.publish(path)
        goal = dict(zip(path.joint_names, path.points[-1].positions))
        duration = path.points[-1].time_from_start.to_sec()
        end = time.time() + H.within(duration + 10, "waiting for the arm to arrive")
        while time.time() < end:
            now = dict(zip(self.js.name, self.js.position))
            if max(abs(now[n] - g) for n, g in goal.items()) < 0.005:
                return
            time.sleep(0.02)
        self.fail("the arm did not reach the goal:\n" + H.tail("sim"))

    def test_advised_exploration_matches_the_autonomous_cli_run(self):
        first = self.capture(0.0)
        self.assertTrue(first.ok, first.message)
        self.assertGreater(first.revealed_voxels, 0)
        views, distance, known = 0, 0.0, first.known_fraction
        for views in range(1, MAX_VIEWS + 1):
            advice = self.nbv(1, True)
            self.assertTrue(advice.ok, advice.message)
            if advice.done:
                break
            self.check_path(advice)
            self.execute(advice.path)
            got = self.capture(0.0)
            self.assertTrue(got.ok, got.message)
            # The path ended at the advised camera pose (within the arm's arrival tolerance).
            want, at = advice.poses[advice.path_candidate].position, got.camera_pose.position
            off = ((want.x - at.x) ** 2 + (want.y - at.y) ** 2 + (want.z - at.z) ** 2) ** 0.5
            FIGURES["max_pose_offset_m"] = max(FIGURES.get("max_pose_offset_m", 0.0), off)
            self.assertLess(off, 0.02, "the planned path ended %.3f m from the advised pose" % off)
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
    run_unittests(H, "ADVISOR", FIGURES)
