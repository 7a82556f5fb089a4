#!/usr/bin/env python3
"""The whole loop over ROS: nbv_sim (the built-in simulator behind the topics, with the judge) and
nbv_explorer on a private roscore, an Explore goal on tests/data/scene_small.yaml against the CLI's
run of the same scene and seed; then the failures a real cell meets, each a named error and no
hang: no camera transform, an arm that never arrives, all-NaN clouds, a preempt mid-move."""

import json
import os
import re
import struct
import subprocess
import sys
import threading
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rosharness import Harness, cli_reference, small_scene  # noqa: E402

H = Harness("e2e")

import actionlib  # noqa: E402
import rospy  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from control_msgs.msg import FollowJointTrajectoryActionGoal, FollowJointTrajectoryActionResult  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import UInt32  # noqa: E402

from nbv_explorer.msg import ExploreAction, ExploreGoal  # noqa: E402
from nbv_explorer.srv import SaveMap  # noqa: E402
from octomap_msgs.msg import Octomap  # noqa: E402

NODE = os.environ["NBV_EXPLORER_BIN"]
PROBE = os.environ["NBV_OCTOMAP_PROBE"]
NBV = os.environ["NBV_BIN"]
SMALL = small_scene()
SCENE, CONFIG = SMALL["scene"], SMALL["config"]
VOLUME_MIN, VOLUME_MAX = SMALL["volume_min"], SMALL["volume_max"]
TIMES = {}


def joint_change(a, b):
    """The largest change of a joint between two joint_states ({name: position})."""
    return max(abs(a[n] - b[n]) for n in a)


def probe(mode, path):
    r = subprocess.run([PROBE, mode, path, "0.04"] + [str(v) for v in VOLUME_MIN + VOLUME_MAX],
                       capture_output=True, text=True, timeout=H.within(30))
    if r.returncode != 0:
        raise AssertionError("octomap_probe: " + r.stderr)
    m = re.search(r"voxels (\d+) known (\d+)", r.stdout)
    return int(m.group(1)), int(m.group(2))


class Cell:
    """One simulator + explorer pair, stopped (by process id) when the scenario ends."""

    def __init__(self, name, sim_args=(), node_params=None):
        self.name = name
        self.sim = H.start("sim_" + name, ["roslaunch", "--disable-title", "nbv_sim", "sim.launch", "scene:=" + SCENE,
                                           "config_file:=" + CONFIG] + list(sim_args))
        params = {"config_file": CONFIG, "exploration_volume/min": VOLUME_MIN, "exploration_volume/max": VOLUME_MAX,
                  "tf_timeout": 0.5, "cloud_timeout": 2.0, "stall_timeout_s": 1.5, "velocity_scale": 1.0,
                  "run_dir": os.path.join(H.tmp, "runs_" + name)}
        params.update(node_params or {})
        for k, v in params.items():
            rospy.set_param("/nbv_explorer/" + k, v)
        self.node = H.start("explorer_" + name, [NODE])
        self.client = actionlib.SimpleActionClient("/nbv_explorer/explore", ExploreAction)
        if not self.client.wait_for_server(rospy.Duration(H.within(60, "waiting for the action server"))):
            raise AssertionError("no action server:\n" + H.tail("explorer_" + name))
        self.wait_for_sim()

    def wait_for_sim(self):
        end = time.time() + H.within(60)
        while time.time() < end:
            topics = [t for t, _ in rospy.get_published_topics()]
            if "/cloud" in topics and "/joint_states" in topics:
                return
            time.sleep(0.2)
        raise AssertionError("the simulator publishes no cloud/joint_states:\n" + H.tail("sim_" + self.name))

    def close(self):
        H.stop(self.node)
        H.stop(self.sim, timeout=20)
        H.procs = [p for p in H.procs if p not in (self.node, self.sim)]


class EndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("nbv_e2e_test", anonymous=True, disable_signals=True)
        # The CLI's run of the same scene, config and seed: the reference.
        t = time.time()
        cls.cli = cli_reference(H, SCENE, CONFIG)
        TIMES["cli_wall_s"] = time.time() - t

    def test_0_explore_matches_the_cli(self):
        cell = Cell("ok")
        try:
            feedback = []
            collisions = []
            rospy.Subscriber("/nbv_sim/collisions", UInt32, lambda m: collisions.append(m.data))
            maps = []
            sub = rospy.Subscriber("/nbv_explorer/octomap", Octomap, maps.append)
            t = time.time()
            cell.client.send_goal(ExploreGoal(), feedback_cb=feedback.append)
            self.assertTrue(cell.client.wait_for_result(rospy.Duration(H.within(200, "waiting for the goal's result"))), "no result:\n" + H.tail("explorer_ok"))
            TIMES["ros_wall_s"] = time.time() - t
            res = cell.client.get_result()
            self.assertEqual(cell.client.get_state(), GoalStatus.SUCCEEDED, cell.client.get_goal_status_text())
            summary = json.loads(res.summary_json)
            TIMES["ros_iterations"] = res.iterations
            TIMES["cli_iterations"] = self.cli["iterations"]
            TIMES["ros_total_time_s"] = summary["total_time_s"]
            TIMES["cli_total_time_s"] = self.cli["total_time_s"]
            TIMES["ros_known"] = res.known_fraction
            TIMES["cli_known"] = self.cli["known_fraction"]
            self.assertGreaterEqual(res.iterations, 3)
            done = sorted({f.iteration for f in feedback if f.stage == "iteration"})
            self.assertEqual(done, list(range(res.iterations)), "feedback for each iteration")
            self.assertLessEqual(abs(res.known_fraction - self.cli["known_fraction"]), 0.02,
                                 "ROS %.4f vs CLI %.4f" % (res.known_fraction, self.cli["known_fraction"]))
            time.sleep(0.5)
            self.assertTrue(collisions, "no judge count from nbv_sim")
            self.assertEqual(collisions[-1], 0)
            # The latched map, decoded by OctoMap, has the run's known voxels; so has ~save_map's .bt.
            sub.unregister()
            latched = []
            rospy.Subscriber("/nbv_explorer/octomap", Octomap, latched.append)
            end = time.time() + H.within(10)
            while not latched and time.time() < end:
                time.sleep(0.05)
            self.assertTrue(latched, "no latched map")
            payload = os.path.join(H.tmp, "latched.bin")
            with open(payload, "wb") as f:
                f.write(struct.pack("%db" % len(latched[0].data), *latched[0].data))
            voxels, known = probe("msg", payload)
            self.assertEqual(known, round(res.known_fraction * voxels))
            bt = os.path.join(H.tmp, "e2e.bt")
            save = H.proxy("/nbv_explorer/save_map", SaveMap)(bt)
            self.assertTrue(save.ok, save.message)
            self.assertEqual(probe("bt", bt), (voxels, known))
        finally:
            cell.close()

    def run_failing(self, name, sim_args, expect_reason, expect_text, node_params=None):
        cell = Cell(name, sim_args, node_params)
        try:
            t = time.time()
            cell.client.send_goal(ExploreGoal(max_iterations=3))
            self.assertTrue(cell.client.wait_for_result(rospy.Duration(H.within(90, "waiting for the goal's result"))), "hang:\n" + H.tail("explorer_" + name))
            self.assertLess(time.time() - t, 90)
            res = cell.client.get_result()
            self.assertEqual(cell.client.get_state(), GoalStatus.ABORTED)
            self.assertEqual(res.stop_reason, expect_reason)
            self.assertIn(expect_text, res.summary_json + cell.client.get_goal_status_text())
        finally:
            cell.close()

    def test_1_no_camera_transform(self):
        self.run_failing("no_tf", ["no_tf:=true"], "sensor_failure", "no transform from 'camera_optical_frame'")

    def test_2_arm_never_arrives(self):
        self.run_failing("drop", ["drop_commands:=true"], "arm_failure",
                         "did not reach the goal: no progress along the path for stall_timeout_s")

    def test_3_all_nan_clouds(self):
        self.run_failing("nan", ["nan_clouds:=true"], "sensor_failure", "has no finite point")

    def test_4_preempt_mid_move(self):
        """The arm is seen moving on joint_states, then the goal is preempted: the controller's
        FollowJointTrajectory goal ends preempted, and the arm stands still short of the goal."""
        cell = Cell("preempt", node_params={"velocity_scale": 0.3})
        try:
            js, goals, results = [], [], []
            subs = [rospy.Subscriber("/joint_states", JointState, lambda m: js.append((time.time(), dict(zip(m.name, m.position))))),
                    rospy.Subscriber("/arm_controller/follow_joint_trajectory/goal", FollowJointTrajectoryActionGoal,
                                     goals.append),
                    rospy.Subscriber("/arm_controller/follow_joint_trajectory/result",
                                     FollowJointTrajectoryActionResult, results.append)]
            moving = threading.Event()
            cell.client.send_goal(ExploreGoal(), feedback_cb=lambda f: f.stage == "move" and moving.set())
            self.assertTrue(moving.wait(H.within(90, "waiting for a move")), "never reached a move")
            # Moving: the joints change by over 0.02 rad since the move began.
            q_move = js[-1][1]
            end = time.time() + H.within(10, "waiting for the arm to move")
            while time.time() < end and joint_change(js[-1][1], q_move) < 0.02:
                time.sleep(0.02)
            self.assertGreaterEqual(joint_change(js[-1][1], q_move), 0.02,
                                    "the arm never moved on joint_states:\n" + H.tail("sim_preempt"))
            self.assertTrue(goals, "no FollowJointTrajectory goal was sent")
            goal = goals[-1]
            t = time.time()
            cell.client.cancel_goal()
            self.assertTrue(cell.client.wait_for_result(rospy.Duration(H.within(30, "waiting for the goal's result"))),
                            "hang after preempt")
            self.assertLess(time.time() - t, 15)
            self.assertEqual(cell.client.get_state(), GoalStatus.PREEMPTED)
            self.assertEqual(cell.client.get_result().stop_reason, "interrupted")
            # The controller's trajectory was cancelled: its goal ends PREEMPTED, not succeeded.
            end = time.time() + H.within(5, "waiting for the controller's result")
            mine = []
            while time.time() < end and not mine:
                mine = [r for r in results if r.status.goal_id.id == goal.goal_id.id]
                time.sleep(0.05)
            self.assertTrue(mine, "the controller's goal %s never ended" % goal.goal_id.id)
            self.assertEqual(mine[-1].status.status, GoalStatus.PREEMPTED, mine[-1].status.text)
            # Stopped: over 1 s of joint_states the joints move by under 1e-4 rad, short of the goal.
            time.sleep(0.3)
            t0 = time.time()
            still_s = H.within(1.0, "watching the arm stand still")
            time.sleep(still_s)
            window = [q for ts, q in js if ts >= t0]
            self.assertGreater(len(window), 10, "joint_states stopped coming")
            drift = max(joint_change(q, window[0]) for q in window)
            self.assertLess(drift, 1e-4, "the arm kept moving after the preempt (%.5f rad in %.1f s)" % (drift, still_s))
            last = dict(zip(goal.goal.trajectory.joint_names, goal.goal.trajectory.points[-1].positions))
            self.assertGreater(joint_change(last, window[-1]), 0.01,
                               "the arm was at its goal: the preempt stopped nothing")
            for sub in subs:
                sub.unregister()
            # The move was cut (not waited for): its iteration records the fault.
            it_dir = os.path.join(H.tmp, "runs_preempt", "goal_1", "iterations")
            records = ""
            for name in sorted(os.listdir(it_dir)):
                with open(os.path.join(it_dir, name)) as f:
                    records += f.read()
            self.assertIn("motion aborted (goal preempted)", records)
        finally:
            cell.close()


if __name__ == "__main__":
    try:
        result = unittest.main(exit=False, verbosity=2).result
    finally:
        H.stop_all()
        if TIMES:
            print("E2E_TIMES " + json.dumps(TIMES))
    sys.exit(0 if result.wasSuccessful() else 1)
