#!/usr/bin/env python3
"""Trajectories a controller accepts (issue 25), against nbv_sim's FollowJointTrajectory server:
every sent trajectory stays within the robot file's acceleration limits (scaled), a whole
exploration at 50 % speed scaling has no arm fault, a 5 s pause mid-move completes, an aborted
goal ends the run with the controller's error code by name; the vendored control_msgs has
upstream's md5sums."""

import os
import subprocess
import sys
import threading
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rosharness import Harness, run_unittests  # noqa: E402

H = Harness("motion")

import actionlib  # noqa: E402
import rospy  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from control_msgs.msg import FollowJointTrajectoryActionGoal  # noqa: E402
from std_srvs.srv import SetBool  # noqa: E402

from nbv_explorer.msg import ExploreAction, ExploreGoal  # noqa: E402

SRC = os.environ["NBV_DATA_DIR"]
NODE = os.environ["NBV_EXPLORER_BIN"]
SCENE = os.path.join(SRC, "tests/data/scene_small.yaml")
CONFIG = os.path.join(SRC, "tests/data/config_fast.yaml")
VOLUME_MIN, VOLUME_MAX = [0.7, -0.4, 0.4], [1.3, 0.4, 0.9]  # scene_small.yaml
# robots/ur10e.yaml: 5 rad/s^2 on every joint; the URDF's velocities.
ACC_LIMIT = 5.0
VEL_LIMIT = [2.0944, 2.0944, 3.1416, 3.1416, 3.1416, 3.1416]
VELOCITY_SCALE, ACCELERATION_SCALE = 1.0, 0.5
# control_msgs 1.5.2 as generated upstream (rosserial's ros_lib of control_msgs).
UPSTREAM_MD5 = {"control_msgs/FollowJointTrajectoryAction": "bc4f9b743838566551c0390c65f1a248",
                "control_msgs/FollowJointTrajectoryGoal": "69636787b6ecbde4d61d711979bc7ecb",
                "control_msgs/FollowJointTrajectoryResult": "493383b18409bfb604b4e26c676401d2"}
FIGURES = {}


class Rig:
    """nbv_sim + nbv_explorer (action interface), stopped by process id when a scenario ends."""

    def __init__(self, name, sim_args=(), node_params=None):
        self.name = name
        self.sim = H.start("sim_" + name, ["roslaunch", "--disable-title", "nbv_sim", "sim.launch", "scene:=" + SCENE,
                                           "config_file:=" + CONFIG] + list(sim_args))
        params = {"config_file": CONFIG, "exploration_volume/min": VOLUME_MIN, "exploration_volume/max": VOLUME_MAX,
                  "cloud_timeout": 2.0, "trajectory_interface": "action", "velocity_scale": VELOCITY_SCALE,
                  "acceleration_scale": ACCELERATION_SCALE, "stall_timeout_s": 3.0,
                  "run_dir": os.path.join(H.tmp, "runs_" + name)}
        params.update(node_params or {})
        if rospy.has_param("/nbv_explorer"):
            rospy.delete_param("/nbv_explorer")  # the previous scenario's parameters
        for k, v in params.items():
            rospy.set_param("/nbv_explorer/" + k, v)
        self.goals = []
        self.sub = rospy.Subscriber("/arm_controller/follow_joint_trajectory/goal", FollowJointTrajectoryActionGoal,
                                    self.goals.append)
        self.node = H.start("explorer_" + name, [NODE])
        self.client = actionlib.SimpleActionClient("/nbv_explorer/explore", ExploreAction)
        if not self.client.wait_for_server(rospy.Duration(H.within(60, "waiting for the action server"))):
            raise AssertionError("no explore server:\n" + H.tail("explorer_" + name))
        H.wait_for_service("/nbv_sim/pause", 60)

    def explore(self, goal, timeout=400, feedback_cb=None):
        self.client.send_goal(goal, feedback_cb=feedback_cb)
        if not self.client.wait_for_result(rospy.Duration(H.within(timeout, "waiting for the goal's result"))):
            raise AssertionError("no result:\n" + H.tail("explorer_" + self.name))
        return self.client.get_state(), self.client.get_result()

    def records(self):
        it_dir = os.path.join(H.tmp, "runs_" + self.name, "goal_1", "iterations")
        text = ""
        for name in sorted(os.listdir(it_dir)):
            with open(os.path.join(it_dir, name)) as f:
                text += f.read()
        return text

    def close(self):
        self.sub.unregister()
        H.stop(self.node)
        H.stop(self.sim, timeout=20)
        H.procs = [p for p in H.procs if p not in (self.node, self.sim)]


class Motion(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("nbv_motion_test", anonymous=True, disable_signals=True)

    def check_limits(self, goals):
        """Every point's acceleration, and the acceleration between consecutive points, within the
        scaled limits; every point carries velocities and accelerations; the last is at rest."""
        self.assertTrue(goals, "no FollowJointTrajectory goal was sent")
        largest = 0.0
        for g in goals:
            pts = g.goal.trajectory.points
            self.assertTrue(pts)
            for p in pts:
                self.assertEqual(len(p.velocities), 6)
                self.assertEqual(len(p.accelerations), 6)
                for j in range(6):
                    largest = max(largest, abs(p.accelerations[j]) / (ACCELERATION_SCALE * ACC_LIMIT))
                    self.assertLessEqual(abs(p.velocities[j]), VELOCITY_SCALE * VEL_LIMIT[j] + 1e-9)
            for a, b in zip(pts, pts[1:]):
                dt = (b.time_from_start - a.time_from_start).to_sec()
                self.assertGreater(dt, 0)
                for j in range(6):
                    self.assertLessEqual(abs(b.velocities[j] - a.velocities[j]) / dt,
                                         ACCELERATION_SCALE * ACC_LIMIT + 1e-6)
            self.assertEqual(list(pts[-1].velocities), [0.0] * 6)
            self.assertEqual(list(pts[-1].accelerations), [0.0] * 6)
        self.assertLessEqual(largest, 1 + 1e-9)
        return largest

    def test_0_md5_equals_upstream(self):
        for msg, md5 in UPSTREAM_MD5.items():
            out = subprocess.run(["rosmsg", "md5", msg], capture_output=True, text=True, timeout=H.within(30)).stdout.strip()
            self.assertEqual(out, md5, msg)

    def test_1_half_speed_scaling_explores_without_a_fault(self):
        rig = Rig("half", ["speed_scaling:=0.5"])
        try:
            t = time.time()
            state, res = rig.explore(ExploreGoal())
            FIGURES["half_speed_wall_s"] = round(time.time() - t, 1)
            self.assertEqual(state, GoalStatus.SUCCEEDED, rig.client.get_goal_status_text())
            self.assertNotEqual(res.stop_reason, "arm_failure")
            self.assertGreaterEqual(res.iterations, 3)
            records = rig.records()
            self.assertNotIn("no progress along the path", records)
            self.assertNotIn("motion stopped", records)
            FIGURES["half_speed_iterations"] = res.iterations
            FIGURES["half_speed_known"] = round(res.known_fraction, 4)
            FIGURES["goals_sent"] = len(rig.goals)
            FIGURES["largest_acceleration_over_limit"] = round(self.check_limits(rig.goals), 4)
            FIGURES["longest_goal_s"] = round(max(g.goal.trajectory.points[-1].time_from_start.to_sec()
                                                  for g in rig.goals), 2)
        finally:
            rig.close()

    def test_2_a_5s_pause_mid_move_completes(self):
        rig = Rig("pause", node_params={"stall_timeout_s": 8.0, "velocity_scale": 0.3})
        try:
            moving = threading.Event()
            pause = H.proxy("/nbv_sim/pause", SetBool)

            def pauser():
                if not moving.wait(H.within(120, "waiting for a move")):
                    return
                time.sleep(0.3)
                pause(True)
                time.sleep(5.0)
                pause(False)
            th = threading.Thread(target=pauser)
            th.start()
            state, res = rig.explore(ExploreGoal(max_iterations=2),
                                     feedback_cb=lambda f: f.stage == "move" and moving.set())
            th.join()
            self.assertTrue(moving.is_set(), "never reached a move")
            self.assertEqual(state, GoalStatus.SUCCEEDED, rig.client.get_goal_status_text())
            self.assertNotEqual(res.stop_reason, "arm_failure")
            self.assertNotIn("motion stopped", rig.records())
            self.check_limits(rig.goals)
        finally:
            rig.close()

    def test_3_an_aborted_goal_is_a_named_error(self):
        rig = Rig("abort", ["abort_goals_after_s:=0.3"])
        try:
            state, res = rig.explore(ExploreGoal(max_iterations=3), timeout=H.within(120))
            self.assertEqual(state, GoalStatus.ABORTED)
            self.assertEqual(res.stop_reason, "arm_failure")
            text = res.summary_json + rig.client.get_goal_status_text()
            self.assertIn("ended ABORTED: PATH_TOLERANCE_VIOLATED (-4): failure injection", text)
        finally:
            rig.close()


if __name__ == "__main__":
    run_unittests(H, "MOTION_FIGURES", FIGURES)
