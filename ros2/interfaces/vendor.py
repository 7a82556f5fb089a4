#!/usr/bin/env python3
"""Copies the upstream ROS 2 interface definitions nbv_ros2 needs, with every type they
reference, from local clones of their repositories at ROS 2 Humble's branches, and writes
SOURCES.txt (repository, commit, path of each file). Run once per upstream update:

  python3 ros2/interfaces/vendor.py MIRRORS_DIR

MIRRORS_DIR holds owner+name/repo git directories (bare or not) of the repositories below.
The files are copied byte for byte: interface definitions are facts, not ours to edit.
"""
import pathlib
import re
import subprocess
import sys

# package -> (repository, branch, folder of the package inside the repository)
UPSTREAM = {
    "builtin_interfaces": ("ros2/rcl_interfaces", "humble", "builtin_interfaces"),
    "action_msgs": ("ros2/rcl_interfaces", "humble", "action_msgs"),
    "unique_identifier_msgs": ("ros2/unique_identifier_msgs", "humble", ""),
    "std_msgs": ("ros2/common_interfaces", "humble", "std_msgs"),
    "geometry_msgs": ("ros2/common_interfaces", "humble", "geometry_msgs"),
    "sensor_msgs": ("ros2/common_interfaces", "humble", "sensor_msgs"),
    "trajectory_msgs": ("ros2/common_interfaces", "humble", "trajectory_msgs"),
    "visualization_msgs": ("ros2/common_interfaces", "humble", "visualization_msgs"),
    "nav_msgs": ("ros2/common_interfaces", "humble", "nav_msgs"),
    "std_srvs": ("ros2/common_interfaces", "humble", "std_srvs"),
    "tf2_msgs": ("ros2/geometry2", "humble", "tf2_msgs"),
    "control_msgs": ("ros-controls/control_msgs", "humble", "control_msgs"),
    "octomap_msgs": ("OctoMap/octomap_msgs", "ros2", ""),
    "rmw_dds_common": ("ros2/rmw_dds_common", "humble", "rmw_dds_common"),
}
# What the node publishes, subscribes to or calls; everything they reference follows.
ROOTS = [
    "builtin_interfaces/msg/Time", "sensor_msgs/msg/PointCloud2", "sensor_msgs/msg/Image",
    "sensor_msgs/msg/CameraInfo", "sensor_msgs/msg/JointState", "tf2_msgs/msg/TFMessage",
    "trajectory_msgs/msg/JointTrajectory", "control_msgs/action/FollowJointTrajectory",
    "visualization_msgs/msg/MarkerArray", "geometry_msgs/msg/PoseArray", "nav_msgs/msg/Path",
    "octomap_msgs/msg/Octomap", "std_srvs/srv/Trigger",
    # Every action's services and feedback/status topics use these (rosidl's action expansion).
    "action_msgs/msg/GoalStatusArray", "action_msgs/srv/CancelGoal",
    "unique_identifier_msgs/msg/UUID",
    # What rmw_cyclonedds publishes on ros_discovery_info: the graph's node list (ros2 node list).
    "rmw_dds_common/msg/ParticipantEntitiesInfo",
]
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
              "int32", "uint32", "int64", "uint64", "string", "wstring"}
EXT = {"msg": ".msg", "srv": ".srv", "action": ".action"}


def git(repo_dir, *args):
    return subprocess.run(["git", "-C", str(repo_dir), *args], check=True, capture_output=True,
                          text=True).stdout


def referenced(pkg, text):
    """Message types the definition's fields name, as package/msg/Name."""
    out = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or line.startswith("---"):
            continue
        # Array and bound suffixes off: "string<=8[<=3]" -> "string"; constants are primitives.
        base = re.sub(r"(<=\d+)?(\[[^\]]*\])?$", "", line.split()[0])
        if base in PRIMITIVES:
            continue
        if "/" in base:
            dep_pkg, name = base.split("/")[0], base.split("/")[-1]
        else:
            dep_pkg, name = pkg, base
        out.append(f"{dep_pkg}/msg/{name}")
    return out


def main(mirrors):
    out_dir = pathlib.Path(__file__).resolve().parent
    todo, done, sources = list(ROOTS), set(), []
    while todo:
        full = todo.pop()
        if full in done:
            continue
        done.add(full)
        pkg, kind, name = full.split("/")
        repo, branch, folder = UPSTREAM[pkg]
        repo_dir = pathlib.Path(mirrors) / repo.replace("/", "+") / "repo"
        commit = git(repo_dir, "rev-parse", branch).strip()
        path = "/".join(p for p in (folder, kind, name + EXT[kind]) if p)
        text = git(repo_dir, "show", f"{commit}:{path}")
        dest = out_dir / pkg / kind / (name + EXT[kind])
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_text(text)
        sources.append(f"{pkg}/{kind}/{name}{EXT[kind]}  https://github.com/{repo}/blob/{commit}/{path}")
        todo.extend(referenced(pkg, text))
    (out_dir / "SOURCES.txt").write_text(
        "# Vendored byte for byte by vendor.py (ROS 2 Humble branches); file  upstream\n"
        + "\n".join(sorted(sources)) + "\n")


if __name__ == "__main__":
    main(sys.argv[1])
