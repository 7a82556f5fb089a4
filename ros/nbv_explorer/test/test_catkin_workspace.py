#!/usr/bin/env python3
"""ctest ros_catkin_workspace (docs/ROS.md, "Install"): the ROS packages as a user's catkin
workspace builds them, against the installed engine (fixture nbv_install: `cmake --install
--component nbv` into PREFIX). catkin_make builds and installs ros/'s packages from a fresh
workspace of symlinks; then, with only the install space sourced, explorer.launch runs from it
with its defaults (the installed config and robot files) and answers a service call.

  test_catkin_workspace.py PREFIX WORKDIR [CMAKE ARGS...]"""

import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rosharness  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROS_SRC = os.path.normpath(os.path.join(HERE, "..", ".."))
# Seconds for each bounded step: the launch and the calls, and the build gets the rest of the
# budget (rosharness.BUDGET_S, ctest's TIMEOUT less the stop margin).
LAUNCH_S, CALL_S = 30, 15
BUILD_S = rosharness.BUDGET_S - LAUNCH_S - 6 * CALL_S


def fail(msg, log=None):
    if log and os.path.exists(log):
        with open(log) as f:
            sys.stdout.write("".join(f.readlines()[-60:]))
    print("FAIL: " + msg)
    sys.exit(1)


def sourced_env(setup, base):
    """The environment after `source setup` (catkin's setup.bash), from `base`."""
    r = subprocess.run(["bash", "-c", 'source "$0" && env -0', setup], env=base, capture_output=True, timeout=30)
    if r.returncode != 0:
        fail("sourcing %s failed: %s" % (setup, r.stderr.decode()))
    return dict(kv.split("=", 1) for kv in r.stdout.decode().split("\0") if "=" in kv)


def main():
    prefix, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    cmake_args = sys.argv[3:]
    if not os.path.exists(os.path.join(prefix, "lib/cmake/nbv/nbvConfig.cmake")):
        fail("no installed nbv under %s (the install_engine test sets it up)" % prefix)
    shutil.rmtree(work, ignore_errors=True)
    src = os.path.join(work, "src")
    os.makedirs(src)
    # The message packages Debian lacks are vendored; a distribution's own wins (ros/CMakeLists.txt).
    pkgs = ["nbv_explorer", "nbv_sim"] + [m for m in ("octomap_msgs", "control_msgs")
                                          if not os.path.exists("/usr/share/%s/cmake/%sConfig.cmake" % (m, m))]
    for p in pkgs:
        os.symlink(os.path.join(ROS_SRC, p), os.path.join(src, p))

    # A user's shell: ROS from /usr and the engine's prefix, nothing of this build tree.
    base = {k: v for k, v in os.environ.items()
            if not k.startswith(("ROS_", "NBV_", "CMAKE_", "PYTHONPATH", "LD_LIBRARY_PATH"))}
    base["CMAKE_PREFIX_PATH"] = prefix + ":/usr"
    log = os.path.join(work, "catkin_make.log")
    t0 = time.time()
    with open(log, "w") as out:
        try:
            r = subprocess.run(["catkin_make", "-C", work, "install", "-DCMAKE_BUILD_TYPE=Release",
                                "-DPYTHON_EXECUTABLE=/usr/bin/python3", "-DCATKIN_ENABLE_TESTING=OFF"] + cmake_args +
                               ["-j%d" % min(2, os.cpu_count() or 1)],
                               env=base, stdout=out, stderr=subprocess.STDOUT, timeout=BUILD_S)
        except subprocess.TimeoutExpired:
            fail("catkin_make did not finish within %d s" % BUILD_S, log)
    if r.returncode != 0:
        fail("catkin_make install of %s against %s failed" % (", ".join(pkgs), prefix), log)
    print("catkin_make install: %.0f s" % (time.time() - t0))

    install = os.path.join(work, "install")
    env = sourced_env(os.path.join(install, "setup.bash"), base)
    data = os.path.join(prefix, "share", "nbv")
    if os.path.realpath(env.get("NBV_DATA_DIR", "")) != os.path.realpath(data):
        fail("the install space's setup.bash sets NBV_DATA_DIR=%r, not the engine's %s"
             % (env.get("NBV_DATA_DIR"), data))
    for pkg in ("nbv_explorer", "nbv_sim"):
        # rospkg, what roslaunch's $(find) uses (Debian has no rospack binary).
        r = subprocess.run(["/usr/bin/python3", "-c", "import rospkg, sys; print(rospkg.RosPack().get_path(sys.argv[1]))",
                            pkg], env=env, capture_output=True, text=True, timeout=CALL_S)
        if not r.stdout.strip().startswith(install):
            fail("rospkg finds %s at %r, not in the install space %s: %s" % (pkg, r.stdout.strip(), install, r.stderr))
    for launch in ("nbv_explorer/launch/explorer.launch", "nbv_sim/launch/sim.launch",
                   "nbv_sim/launch/explore_sim.launch"):
        if not os.path.exists(os.path.join(install, "share", launch)):
            fail("%s is not installed" % launch)

    # One launch from the install space, on its defaults: the node reads the installed config and
    # robot (no tf yet, so it waits, ready), and answers ~reset.
    os.environ.clear()
    os.environ.update(env)
    h = rosharness.Harness("catkin_ws")
    try:
        h.start("explorer", ["roslaunch", "--wait", "nbv_explorer", "explorer.launch"])
        end = time.time() + LAUNCH_S
        ready = ""
        while time.time() < end and "ready" not in ready:
            time.sleep(0.5)
            ready = h.tail("explorer", 200)
        if "nbv_explorer: ready" not in ready:
            fail("explorer.launch from the install space did not report ready within %d s:\n%s" % (LAUNCH_S, ready))
        config = os.path.join(data, "configs", "default.yaml")
        if ("config " + config) not in ready:
            fail("the launched node did not read the installed %s:\n%s" % (config, ready))
        r = subprocess.run(["rosservice", "call", "/nbv_explorer/reset"], capture_output=True, text=True,
                           timeout=CALL_S)
        if r.returncode != 0 or "success: True" not in r.stdout:
            fail("rosservice call /nbv_explorer/reset: %s %s" % (r.stdout, r.stderr))
    finally:
        h.stop_all()
    print("ok: ros/ built as a catkin workspace against %s; explorer.launch ran from %s" % (prefix, install))


if __name__ == "__main__":
    main()
