#!/usr/bin/env python3
"""Depth image input (issue 25): nbv_sim publishes each frame as a depth image with its
CameraInfo, once 16UC1 (mm) and once 32FC1 (m), and nbv_explorer with ~depth_image explores
tests/data/scene_small.yaml from them to the coverage of the CLI's run of the same scene and seed
(within 2 points), with no judged collision."""

import json
import os
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rosharness import Harness, run_unittests, cli_reference, small_scene  # noqa: E402

H = Harness("depth")

import actionlib  # noqa: E402
import rospy  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from std_msgs.msg import UInt32  # noqa: E402

from nbv_explorer.msg import ExploreAction, ExploreGoal  # noqa: E402

NODE = os.environ["NBV_EXPLORER_BIN"]
NBV = os.environ["NBV_BIN"]
SMALL = small_scene()
SCENE, CONFIG = SMALL["scene"], SMALL["config"]
VOLUME_MIN, VOLUME_MAX = SMALL["volume_min"], SMALL["volume_max"]
FIGURES = {}


class DepthInput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("nbv_depth_test", anonymous=True, disable_signals=True)
        cls.cli = cli_reference(H, SCENE, CONFIG)
        FIGURES["cli_known"] = cls.cli["known_fraction"]

    def explore_from(self, encoding):
        name = encoding.lower()
        sim = H.start("sim_" + name, ["roslaunch", "--disable-title", "nbv_sim", "sim.launch", "scene:=" + SCENE,
                                      "config_file:=" + CONFIG, "depth_image:=" + encoding])
        if rospy.has_param("/nbv_explorer"):
            rospy.delete_param("/nbv_explorer")
        params = {"config_file": CONFIG, "exploration_volume/min": VOLUME_MIN, "exploration_volume/max": VOLUME_MAX,
                  "cloud_timeout": 2.0, "depth_image": True, "velocity_scale": 1.0, "acceleration_scale": 1.0,
                  "run_dir": os.path.join(H.tmp, "runs_" + name)}
        for k, v in params.items():
            rospy.set_param("/nbv_explorer/" + k, v)
        node = H.start("explorer_" + name, [NODE])
        collisions = []
        sub = rospy.Subscriber("/nbv_sim/collisions", UInt32, lambda m: collisions.append(m.data))
        try:
            client = actionlib.SimpleActionClient("/nbv_explorer/explore", ExploreAction)
            self.assertTrue(client.wait_for_server(rospy.Duration(H.within(60, "waiting for the action server"))), H.tail("explorer_" + name))
            client.send_goal(ExploreGoal())
            self.assertTrue(client.wait_for_result(rospy.Duration(H.within(300, "waiting for the goal's result"))), "no result:\n" + H.tail("explorer_" + name))
            self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED, client.get_goal_status_text())
            res = client.get_result()
            summary = json.loads(res.summary_json)
            self.assertEqual(summary["ros"]["clouds_dropped_malformed"], 0, summary["ros"]["camera_last_problem"])
            self.assertGreater(summary["ros"]["clouds_integrated"], 0)
            self.assertGreaterEqual(res.iterations, 3)
            FIGURES[name + "_known"] = round(res.known_fraction, 4)
            FIGURES[name + "_iterations"] = res.iterations
            self.assertLessEqual(abs(res.known_fraction - self.cli["known_fraction"]), 0.02,
                                 "%s: ROS %.4f vs CLI %.4f" % (encoding, res.known_fraction, self.cli["known_fraction"]))
            time.sleep(0.5)
            self.assertTrue(collisions, "no judge count from nbv_sim")
            self.assertEqual(collisions[-1], 0)
        finally:
            sub.unregister()
            H.stop(node)
            H.stop(sim, timeout=20)
            H.procs = [p for p in H.procs if p not in (node, sim)]

    def test_16uc1_millimetres(self):
        self.explore_from("16UC1")

    def test_32fc1_metres(self):
        self.explore_from("32FC1")


if __name__ == "__main__":
    run_unittests(H, "DEPTH_FIGURES", FIGURES)
