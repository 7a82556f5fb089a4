"""Shared by the ROS tests: a private roscore on a free loopback port, processes started in their
own process groups and stopped (SIGINT, then SIGKILL) by their ids when the test ends, whatever
happens. Nothing here touches a process the test did not start."""

import atexit
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

# Every wait of a ROS test is bounded by what is left of the test's budget: ctest's TIMEOUT less a
# margin for stopping what the test started (nbv_ros_test() in test/CMakeLists.txt sets it), so a
# slow run fails on the wait that overran, by name, before ctest's bare timeout.
BUDGET_S = float(os.environ.get("NBV_TEST_BUDGET_S", "0") or 0) or 540.0


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Harness:
    def __init__(self, name):
        self.name = name
        self.procs = []
        self.tmp = tempfile.mkdtemp(prefix="nbv_ros_%s_" % name)
        self.deadline = time.time() + BUDGET_S
        self.port = free_port()
        os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % self.port
        os.environ["ROS_IP"] = "127.0.0.1"
        os.environ.pop("ROS_HOSTNAME", None)
        os.environ["ROS_LOG_DIR"] = os.path.join(self.tmp, "log")
        atexit.register(self.stop_all)
        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, self._on_signal)
        self.roscore = self.start("roscore", ["roscore", "-p", str(self.port)])
        self.wait_for_master(20)

    def within(self, want_s, what="a wait"):
        """Seconds for a wait of up to want_s: clipped to the test's remaining budget (said on
        stderr); AssertionError naming `what` once the budget is spent."""
        left = self.deadline - time.time()
        if left <= 1.0:
            raise AssertionError("%s: the test's %.0f s budget (NBV_TEST_BUDGET_S, ctest TIMEOUT less the stop "
                                 "margin) is spent" % (what, BUDGET_S))
        if want_s > left:
            sys.stderr.write("rosharness: %s clipped from %.0f s to the budget's remaining %.0f s\n" % (what, want_s, left))
        return min(want_s, left)

    def wait_for_service(self, name, timeout=30):
        import rospy
        try:
            rospy.wait_for_service(name, timeout=self.within(timeout, "waiting for service " + name))
        except rospy.ROSException:
            raise AssertionError("no service %s within %.0f s" % (name, timeout))

    def proxy(self, name, srv, timeout=30, call_timeout=60):
        """A service client whose every call is bounded: waits up to `timeout` for the service,
        then each call(..) returns within call_timeout s (or the budget) or fails naming it."""
        import rospy
        self.wait_for_service(name, timeout)
        return TimedProxy(self, rospy.ServiceProxy(name, srv), name, call_timeout)

    def _on_signal(self, signum, _frame):
        self.stop_all()
        sys.exit(128 + signum)

    def log_path(self, name):
        return os.path.join(self.tmp, name + ".log")

    def start(self, name, argv, env=None):
        log = open(self.log_path(name), "w")
        p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env or os.environ.copy(),
                             start_new_session=True)
        p.log_name = name
        p.log_file = log
        self.procs.append(p)
        return p

    def wait_for_master(self, timeout):
        end = time.time() + timeout
        while time.time() < end:
            try:
                with socket.create_connection(("127.0.0.1", self.port), timeout=0.5):
                    pass
                # The port answers: ask the master itself.
                r = subprocess.run(["rosparam", "get", "/rosdistro"], capture_output=True, timeout=10)
                if r.returncode == 0:
                    return
            except OSError:
                pass
            time.sleep(0.2)
        raise RuntimeError("roscore on port %d did not come up within %d s" % (self.port, timeout))

    def stop(self, p, timeout=10):
        try:
            if p.poll() is not None:
                return p.returncode
            try:
                os.killpg(p.pid, signal.SIGINT)  # the group of a process we started (start_new_session)
            except ProcessLookupError:
                return p.poll()
            try:
                return p.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                return p.wait(5)
        finally:
            if getattr(p, "log_file", None):
                p.log_file.close()

    def stop_all(self):
        for p in reversed(self.procs):
            self.stop(p)
        self.procs = []

    def tail(self, name, lines=40):
        try:
            with open(self.log_path(name)) as f:
                return "".join(f.readlines()[-lines:])
        except OSError:
            return ""


class TimedProxy:
    """rospy's ServiceProxy has no call timeout: the call runs on a daemon thread and the test
    fails, naming the service, when it does not return in time."""

    def __init__(self, harness, proxy, name, timeout):
        self.harness, self.proxy, self.name, self.timeout = harness, proxy, name, timeout

    def __call__(self, *args, **kwargs):
        timeout = self.harness.within(kwargs.pop("timeout", self.timeout), "calling " + self.name)
        out = {}

        def call():
            try:
                out["value"] = self.proxy(*args, **kwargs)
            except Exception as e:  # noqa: BLE001 -- re-raised on the test's thread
                out["error"] = e

        t = threading.Thread(target=call, daemon=True)
        t.start()
        t.join(timeout)
        if t.is_alive():
            raise AssertionError("service call %s did not return within %.0f s" % (self.name, timeout))
        if "error" in out:
            raise out["error"]
        return out["value"]


# The small scene every end-to-end ROS test explores (tests/data/scene_small.yaml) and its volume.
def small_scene():
    src = os.environ["NBV_DATA_DIR"]
    return {"scene": os.path.join(src, "tests/data/scene_small.yaml"),
            "config": os.path.join(src, "tests/data/config_fast.yaml"),
            "volume_min": [0.7, -0.4, 0.4], "volume_max": [1.3, 0.4, 0.9]}


def run_unittests(harness, label="", figures=None):
    """unittest.main for a test script: every process stopped afterwards, the figures it measured
    printed as one `LABEL {json}` line, the exit code from the result."""
    import json
    import unittest
    try:
        result = unittest.main(exit=False, verbosity=2).result
    finally:
        harness.stop_all()
        if figures:
            print(label + " " + json.dumps(figures))
    sys.exit(0 if result.wasSuccessful() else 1)


def cli_reference(harness, scene, config, name="cli"):
    """The CLI's run of the same scene, config and seed (the reference of the end-to-end tests):
    its summary.json."""
    import json
    out = os.path.join(harness.tmp, name)
    r = subprocess.run([os.environ["NBV_BIN"], "explore", "--quiet", "--no-report", "--scene", scene, "--config",
                        config, "--out", out], capture_output=True, text=True,
                       timeout=harness.within(240, "the CLI's reference run"))
    if r.returncode != 0:
        raise AssertionError("the CLI's reference run failed: " + r.stderr)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)
