#!/usr/bin/env python3
"""nbv_explorer on its own private roscore: start-up errors, the action, the services, the topics
and the failure paths a real robot meets (no transform, an all-NaN cloud, an arm that never
arrives, a goal preempted mid-move). The world is this test: tf (a static base and camera),
joint_states of an arm that holds still, and point clouds it publishes. Every process it starts
is stopped when it ends (rosharness)."""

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
from rosharness import Harness  # noqa: E402

H = Harness("node")

import actionlib  # noqa: E402
import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from geometry_msgs.msg import PoseArray, TransformStamped  # noqa: E402
from sensor_msgs.msg import JointState, PointCloud2, PointField  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

from nbv_explorer.msg import ExploreAction, ExploreGoal  # noqa: E402
from nbv_explorer.srv import NextBestView, SaveMap  # noqa: E402
from octomap_msgs.msg import Octomap  # noqa: E402

SRC = os.environ["NBV_DATA_DIR"]
NODE = os.environ["NBV_EXPLORER_BIN"]
PROBE = os.environ["NBV_OCTOMAP_PROBE"]
NBV = os.environ.get("NBV_BIN", "")
CONFIG = os.path.join(SRC, "tests/data/config_fast.yaml")
VOLUME_MIN, VOLUME_MAX = [0.7, -0.4, 0.4], [1.3, 0.4, 0.9]  # tests/data/scene_small.yaml
Q0 = [0.0, -2.0, 1.05, -1.6, -1.5708, 0.0]
JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
          "wrist_3_joint"]
VMAX = [2.0944, 2.0944, 3.1416, 3.1416, 3.1416, 3.1416]  # robots/ur10e.urdf
OCTOMAP_MD5 = "9a45536b45c5e409cd49f04bb2d9999f"  # octomap_msgs/Octomap, published


def cloud_msg(frame, points):
    msg = PointCloud2()
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = frame
    msg.height, msg.width = 1, len(points)
    msg.fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
    msg.point_step, msg.row_step = 12, 12 * len(points)
    msg.data = b"".join(struct.pack("<fff", *p) for p in points)
    return msg


WALL = [(x * 0.05, y * 0.05, 0.7) for x in range(-10, 11) for y in range(-8, 9)]  # camera frame: x = 1.2 m
NAN = [(float("nan"),) * 3] * 200


class World:
    """The arm (joint_states at 50 Hz, never moving) and the camera (a cloud at 10 Hz)."""

    def __init__(self):
        self.cloud = None  # (frame, points) or None
        self.commands = []
        self.lock = threading.Lock()
        self.js = rospy.Publisher("/joint_states", JointState, queue_size=5)
        self.pc = rospy.Publisher("/cloud", PointCloud2, queue_size=2)
        rospy.Subscriber("/arm_controller/command", JointTrajectory, self.on_command)
        self.static = tf2_ros.StaticTransformBroadcaster()
        tfs = []
        for child, xyz, q in [("base_link", (0, 0, 0), (0, 0, 0, 1)),
                              # optical frame looking along world +x (z forward, x right, y down)
                              ("test_camera", (0.5, 0.0, 0.7), (-0.5, 0.5, -0.5, 0.5))]:
            t = TransformStamped()
            t.header.stamp = rospy.Time.now()
            t.header.frame_id, t.child_frame_id = "world", child
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
            (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
             t.transform.rotation.w) = q
            tfs.append(t)
        self.static.sendTransform(tfs)
        rospy.Timer(rospy.Duration(0.02), self.tick_js)
        rospy.Timer(rospy.Duration(0.1), self.tick_cloud)

    def on_command(self, msg):
        with self.lock:
            self.commands.append((time.time(), msg))

    def tick_js(self, _):
        self.js.publish(JointState(name=JOINTS, position=Q0, header=rospy.Header(stamp=rospy.Time.now())))

    def tick_cloud(self, _):
        c = self.cloud
        if c:
            self.pc.publish(cloud_msg(*c))


class Latest:
    def __init__(self, topic, cls):
        self.msg = None
        self.count = 0
        rospy.Subscriber(topic, cls, self.on)

    def on(self, m):
        self.msg = m
        self.count += 1

    def wait(self, timeout=10, after=0):
        end = time.time() + H.within(timeout)
        while time.time() < end and self.count <= after:
            time.sleep(0.05)
        return self.msg if self.count > after else None


def probe(mode, path, res=0.04):
    r = subprocess.run([PROBE, mode, path, str(res)] + [str(v) for v in VOLUME_MIN + VOLUME_MAX],
                       capture_output=True, text=True, timeout=H.within(30))
    if r.returncode != 0:
        raise AssertionError("octomap_probe failed: " + r.stderr)
    m = re.search(r"known (\d+) occupied (\d+)", r.stdout)
    return int(m.group(1)), int(m.group(2))


def set_node_params(extra=None):
    p = {"config_file": CONFIG, "exploration_volume/min": VOLUME_MIN, "exploration_volume/max": VOLUME_MAX,
         "tf_timeout": 0.3, "cloud_timeout": 0.8, "stall_timeout_s": 1.5, "trajectory_interface": "topic", "velocity_scale": 1.0,
         "run_dir": os.path.join(H.tmp, "runs")}
    p.update(extra or {})
    for k, v in p.items():
        rospy.set_param("/nbv_explorer/" + k, v)


class NodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("nbv_explorer_test", anonymous=True, disable_signals=True)
        cls.world = World()
        set_node_params()
        cls.node = H.start("nbv_explorer", [NODE])
        H.wait_for_service("/nbv_explorer/save_map", 30)
        cls.nbv = H.proxy("/nbv_explorer/next_best_view", NextBestView)
        cls.save = H.proxy("/nbv_explorer/save_map", SaveMap)
        cls.reset = H.proxy("/nbv_explorer/reset", Trigger)
        cls.client = actionlib.SimpleActionClient("/nbv_explorer/explore", ExploreAction)
        assert cls.client.wait_for_server(rospy.Duration(H.within(20, "waiting for the action server"))), "no action server"
        cls.markers = Latest("/nbv_explorer/markers", MarkerArray)
        cls.candidates = Latest("/nbv_explorer/candidates", PoseArray)
        cls.octomap = Latest("/nbv_explorer/octomap", Octomap)

    def test_0_graph(self):
        topics = subprocess.run(["rostopic", "list"], capture_output=True, text=True, timeout=H.within(20)).stdout.split()
        for t in ["/cloud", "/joint_states", "/arm_controller/command", "/nbv_explorer/markers",
                  "/nbv_explorer/candidates", "/nbv_explorer/path", "/nbv_explorer/octomap",
                  "/nbv_explorer/explore/goal", "/nbv_explorer/explore/feedback", "/nbv_explorer/explore/result"]:
            self.assertIn(t, topics)
        info = subprocess.run(["rosnode", "info", "/nbv_explorer"], capture_output=True, text=True, timeout=H.within(20)).stdout
        for s in ["/nbv_explorer/next_best_view", "/nbv_explorer/save_map", "/nbv_explorer/reset"]:
            self.assertIn(s, info)
        self.assertIn("/cloud [sensor_msgs/PointCloud2]", info)
        self.assertIn("/nbv_explorer/octomap [octomap_msgs/Octomap]", info)
        with open(os.path.join(H.tmp, "rosnode_info.txt"), "w") as f:
            f.write("\n".join(topics) + "\n\n" + info)
        # The map's type is octomap_msgs/Octomap to the byte: the definition's md5 as rosmsg computes
        # it from ros/octomap_msgs, and the one the generated Python class carries.
        md5 = subprocess.run(["rosmsg", "md5", "octomap_msgs/Octomap"], capture_output=True, text=True,
                             timeout=H.within(20)).stdout.strip()
        self.assertEqual(md5, OCTOMAP_MD5)
        self.assertEqual(Octomap._md5sum, OCTOMAP_MD5)

    def test_1_no_map_and_no_camera(self):
        r = self.save(os.path.join(H.tmp, "none.bt"))
        self.assertFalse(r.ok)
        self.assertIn("no map yet", r.message)
        self.world.cloud = None
        t = time.time()
        r = self.nbv(3, False)
        self.assertFalse(r.ok)
        self.assertIn("no usable cloud on '/cloud'", r.message)
        self.assertLess(time.time() - t, 10)

    def test_2_no_transform_is_dropped_counted_and_named(self):
        self.world.cloud = ("nowhere_optical", WALL)
        r = self.nbv(3, False)
        self.assertFalse(r.ok)
        self.assertIn("no transform from 'nowhere_optical' to 'world'", r.message)
        self.assertIn("tf_timeout", r.message)

    def test_3_all_nan_cloud_is_not_a_frame(self):
        self.world.cloud = ("test_camera", NAN)
        r = self.nbv(3, False)
        self.assertFalse(r.ok)
        self.assertIn("has no finite point (all 200 NaN or infinite)", r.message)

    def test_4_next_best_view_map_and_markers(self):
        self.world.cloud = ("test_camera", WALL)
        before = self.octomap.count
        r = self.nbv(5, False)
        self.assertTrue(r.ok, r.message)
        self.assertGreater(len(r.poses), 0)
        self.assertLessEqual(len(r.poses), 5)
        self.assertEqual(len(r.scores), len(r.poses))
        self.assertEqual(list(r.utilities), sorted(r.utilities, reverse=True))
        self.assertEqual(list(r.joint_names), JOINTS)
        self.assertEqual(len(r.joint_positions), 6 * len(r.poses))
        self.assertEqual(r.header.frame_id, "world")
        self.assertEqual(r.path_candidate, -1)  # no path unless asked
        self.assertEqual(len(r.path.points), 0)
        # The same state ranks the same (the engine's seeded streams): a second call agrees, and
        # one that plans too gives the path from the arm's joints to the planned candidate's.
        again = self.nbv(5, True)
        self.assertEqual(list(again.scores), list(r.scores))
        self.assertGreaterEqual(again.path_candidate, 0, again.message)
        self.assertIn("planned", again.message)
        self.assertEqual(list(again.path.joint_names), JOINTS)
        first, last = again.path.points[0], again.path.points[-1]
        for j in range(6):
            self.assertAlmostEqual(first.positions[j], Q0[j], delta=1e-9)
        self.assertEqual(first.time_from_start.to_sec(), 0)
        self.assertGreater(last.time_from_start.to_sec(), 0)
        self.assertTrue(all(v == 0 for v in first.velocities + last.velocities), "not at rest at an end")
        cand = self.candidates.wait(10)
        self.assertIsNotNone(cand)
        self.assertGreaterEqual(len(cand.poses), len(r.poses))
        markers = self.markers.wait(10)
        namespaces = {m.ns for m in markers.markers}
        for ns in ["occupied", "free", "unknown", "clusters", "candidates", "chosen", "frustum"]:
            self.assertIn(ns, namespaces)
        # The latched map decodes with OctoMap; ~save_map's .bt holds the same voxels.
        msg = self.octomap.wait(10, after=before)
        self.assertIsNotNone(msg)
        self.assertTrue(msg.binary)
        self.assertEqual(msg.id, "OcTree")
        self.assertAlmostEqual(msg.resolution, 0.04)
        payload = os.path.join(H.tmp, "payload.bin")
        with open(payload, "wb") as f:
            f.write(struct.pack("%db" % len(msg.data), *msg.data))
        from_msg = probe("msg", payload)
        self.assertGreater(from_msg[1], 0)
        bt = os.path.join(H.tmp, "map.bt")
        r = self.save(bt)
        self.assertTrue(r.ok, r.message)
        self.assertEqual(probe("bt", bt), from_msg)
        r = self.save(os.path.join(H.tmp, "map.txt"))
        self.assertFalse(r.ok)
        self.assertIn("map.txt", r.message)

    def test_5_bad_goal_config_is_named(self):
        self.client.send_goal(ExploreGoal(config_overrides_yaml="stop: {max_iterations: 0}\n"))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(H.within(30, "waiting for the goal's result"))))
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        text = self.client.get_goal_status_text()
        self.assertIn("config_overrides_yaml", text)
        self.assertIn("max_iterations", text)
        self.assertEqual(self.client.get_result().stop_reason, "error")

    def test_6a_run_directories_take_the_clis_lock(self):
        # The next goal directories are held by another "run" (this test, with the CLI's flock on
        # run.lock): the node must skip them, and hold its own directory's lock while it runs.
        import fcntl
        runs = os.path.join(H.tmp, "runs")
        held = {}
        for k in range(1, 13):
            d = os.path.join(runs, "goal_%d" % k)
            if os.path.exists(d):
                continue
            os.makedirs(d)
            f = open(os.path.join(d, "run.lock"), "w")
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            held[d] = f
        self.assertTrue(held)
        self.world.cloud = ("test_camera", WALL)
        self.client.send_goal(ExploreGoal(max_iterations=1))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(H.within(60, "waiting for the goal's result"))))
        run_dir = json.loads(self.client.get_result().summary_json)["ros"]["run_dir"]
        for f in held.values():
            f.close()
        self.assertNotIn(os.path.normpath(run_dir), {os.path.normpath(d) for d in held})
        self.assertTrue(os.path.isfile(os.path.join(run_dir, "run.lock")))
        self.assertTrue(os.path.isfile(os.path.join(run_dir, "summary.json")))
        # Released when the goal ended.
        with open(os.path.join(run_dir, "run.lock")) as f:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)

    def test_6_arm_that_never_arrives_ends_the_run_named(self):
        self.world.cloud = ("test_camera", WALL)
        with self.world.lock:
            self.world.commands = []
        feedback = []
        t = time.time()
        self.client.send_goal(ExploreGoal(max_iterations=4), feedback_cb=feedback.append)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(H.within(90, "waiting for the goal's result"))), "no result: the node hangs")
        res = self.client.get_result()
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertEqual(res.stop_reason, "arm_failure")
        self.assertIn("did not reach the goal: no progress along the path for stall_timeout_s", self.client.get_goal_status_text())
        self.assertIn("did not reach the goal: no progress along the path for stall_timeout_s", res.summary_json)
        self.assertEqual(res.iterations, 2)  # kArmFaultLimit faults in a row
        stages = {f.stage for f in feedback}
        self.assertTrue({"start", "sample", "evaluate", "plan", "move", "iteration"} <= stages, stages)
        end = time.time() + H.within(5)  # the last stop may still be on its way to this subscriber
        while True:
            with self.world.lock:
                cmds = list(self.world.commands)
            moves = [m for _, m in cmds if m.points]
            if len(cmds) - len(moves) >= 2 or time.time() > end:
                break
            time.sleep(0.05)
        self.assertEqual(len(moves), 2)
        self.assertGreaterEqual(len(cmds) - len(moves), 2)  # each failed move ends with a stop
        for m in moves:  # within the URDF velocity limits (velocity_scale 1.0)
            self.assertEqual(list(m.joint_names), JOINTS)
            prev_t, prev_q = 0.0, Q0
            for p in m.points:
                dt = p.time_from_start.to_sec() - prev_t
                self.assertGreater(dt, 0)
                for j in range(6):
                    self.assertLessEqual(abs(p.positions[j] - prev_q[j]) / dt, VMAX[j] * (1 + 1e-6))
                prev_t, prev_q = p.time_from_start.to_sec(), p.positions
        self.assertLess(time.time() - t, 90)

    def test_7_preempt_mid_move_stops_the_arm(self):
        self.world.cloud = ("test_camera", WALL)
        moving = threading.Event()
        self.client.send_goal(ExploreGoal(max_iterations=4, config_overrides_yaml="seed: 11\n"),
                              feedback_cb=lambda f: f.stage == "move" and moving.set())
        self.assertTrue(moving.wait(H.within(60, "waiting for a move")), "never reached a move")
        with self.world.lock:
            n_before = len(self.world.commands)
        t = time.time()
        self.client.cancel_goal()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(H.within(30, "waiting for the goal's result"))), "no result after preempt: hang")
        self.assertLess(time.time() - t, 10)
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        self.assertEqual(self.client.get_result().stop_reason, "interrupted")
        end = time.time() + H.within(5)
        stopped = False
        while not stopped and time.time() < end:
            with self.world.lock:
                stopped = any(not m.points for _, m in self.world.commands[n_before:])
            time.sleep(0.05)
        self.assertTrue(stopped, "no stop command after the preempt")

    def test_8_reset(self):
        r = self.reset()
        self.assertTrue(r.success, r.message)
        self.assertFalse(self.save(os.path.join(H.tmp, "after_reset.bt")).ok)

    def test_9_shutdown_is_prompt(self):
        t = time.time()
        rc = H.stop(self.node, timeout=15)
        self.assertLess(time.time() - t, 15, "the node did not stop on SIGINT")
        self.assertIsNotNone(rc)


class StartupTest(unittest.TestCase):
    """A bad value fails at start-up with the message the CLI gives for the same file."""

    def test_bad_config_value(self):
        bad = os.path.join(H.tmp, "bad.yaml")
        with open(bad, "w") as f:
            f.write("seed: 7\nstop:\n  max_iterations: 0\n")
        env = dict(os.environ)
        r = subprocess.run([NODE, "__name:=nbv_explorer_bad", "_config_file:=" + bad], capture_output=True,
                           text=True, timeout=H.within(60), env=env)
        self.assertEqual(r.returncode, 2, r.stderr)
        node_line = [l for l in r.stderr.splitlines() if l.startswith("error: ")]
        self.assertEqual(len(node_line), 1, r.stderr)
        self.assertIn("stop.max_iterations", node_line[0])
        if NBV:
            cli = subprocess.run([NBV, "explore", "--config", bad, "--print-config"], capture_output=True, text=True,
                                 timeout=H.within(60))
            self.assertEqual(cli.returncode, 2)
            self.assertEqual(node_line[0], [l for l in cli.stderr.splitlines() if l.startswith("error: ")][0])

    def test_missing_volume(self):
        r = subprocess.run([NODE, "__name:=nbv_explorer_novol", "_config_file:=" + CONFIG], capture_output=True,
                           text=True, timeout=H.within(60))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("~exploration_volume/min", r.stderr)


if __name__ == "__main__":
    try:
        result = unittest.main(exit=False, verbosity=2).result
    finally:
        H.stop_all()
    sys.exit(0 if result.wasSuccessful() else 1)
