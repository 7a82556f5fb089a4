#!/usr/bin/python3
"""Generates, at build time, everything nbv_ros2 needs from the ROS 2 interface definitions:

  1. OUT/idl/PKG/...          rosidl translate --to idl (Debian's rosidl, the ROS 2 adapter);
  2. OUT/dds_idl/PKG/.../dds_ ROS 2's DDS naming (module dds_, trailing _), by rosidl_generator_dds_idl
                              (vendored under ros2/third_party, unmodified);
  3. OUT/dds/PKG/.../dds_     Cyclone DDS C types and topic descriptors, by idlc;
  4. OUT/c, OUT/introspection_c  rosidl's C structs and its introspection type support, by
                              rosidl generate: the description the wire tests check idlc's against;
  5. OUT/nbv_ros2_types.h     NBV_ROS2_TYPE(pkg, kind, Name) for every structure on the wire (each
                              message, each service's request and response, each action's goal,
                              result, feedback and the structures of its services and topics).

  generate.py OUT PKG=DIR [PKG=DIR ...]          generate
  generate.py --list OUT PKG=DIR [PKG=DIR ...]   print the C sources it will write, one a line

DIR holds the package's msg/, srv/ and action/ folders. Needs Debian's /usr/bin/python3 (rosidl).
The programs are NBV_ROSIDL and NBV_IDLC when set (the build passes what CMake found), else
rosidl and idlc from PATH.
"""
import json
import os
import pathlib
import shutil
import subprocess
import sys

from rosidl_pycommon import convert_camel_case_to_lower_case_underscore as snake

HERE = pathlib.Path(__file__).resolve().parent
DDS_IDL_GENERATOR = HERE.parent / "third_party" / "rosidl_generator_dds_idl"
KINDS = {"msg": ".msg", "srv": ".srv", "action": ".action"}
ROSIDL = os.environ.get("NBV_ROSIDL", "rosidl")
IDLC = os.environ.get("NBV_IDLC", "idlc")


def interfaces(pkg_dir):
    """(kind, Name) of every definition in the package, sorted."""
    return [(kind, f.stem) for kind, ext in KINDS.items()
            for f in sorted((pkg_dir / kind).glob("*" + ext))]


def c_sources(out, pkg, kind, name):
    return [out / "dds" / pkg / kind / "dds_" / f"{name}_.c",
            out / "c" / pkg / kind / "detail" / f"{snake(name)}__functions.c",
            out / "introspection_c" / pkg / kind / "detail" / f"{snake(name)}__type_support.c"]


def run(*cmd):
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"generate.py: {' '.join(map(str, cmd))} failed:\n{done.stdout}{done.stderr}")


def generate(out, packages):
    sys.path.insert(0, str(DDS_IDL_GENERATOR))
    from rosidl_generator_dds_idl import generate_dds_idl
    for pkg, pkg_dir in packages.items():
        files = [f"{pkg_dir}:{kind}/{name}{KINDS[kind]}" for kind, name in interfaces(pkg_dir)]
        run(ROSIDL, "translate", "--to", "idl", "-o", out / "idl" / pkg, pkg, *files)
    for pkg, pkg_dir in packages.items():
        tuples = [f"{out / 'idl' / pkg}:{kind}/{name}.idl" for kind, name in interfaces(pkg_dir)]
        args = out / "dds_idl" / f"{pkg}.json"
        args.parent.mkdir(parents=True, exist_ok=True)
        args.write_text(json.dumps({
            "package_name": pkg, "output_dir": str(out / "dds_idl" / pkg),
            "template_dir": str(DDS_IDL_GENERATOR / "resource"), "idl_tuples": tuples,
            "target_dependencies": []}))
        generate_dds_idl(str(args), ["dds_"], None, [])
    for pkg, pkg_dir in packages.items():
        for kind, name in interfaces(pkg_dir):
            # -x final: ROS 2's types are final (plain XCDR1, as rmw_cyclonedds writes them);
            # XTypes type information stays in: rmw_cyclonedds sends none, and Cyclone then
            # matches by type name alone, but the wire test reads member names from it.
            # case-sensitive: ROS names such as UUID_ and its member uuid_ differ only in case.
            run(IDLC, "-x", "final", "-f", "case-sensitive", "-I", out / "dds_idl",
                "-b", out / "dds_idl", "-o", out / "dds", out / "dds_idl" / pkg / kind / "dds_" / f"{name}_.idl")
    for pkg, pkg_dir in packages.items():
        tmp = out / "rosidl" / pkg
        shutil.rmtree(tmp, ignore_errors=True)
        idls = [f"{out / 'idl' / pkg}:{kind}/{name}.idl" for kind, name in interfaces(pkg_dir)]
        run(ROSIDL, "generate", "-o", tmp, "-t", "c", "-ts", "introspection_c",
            "-I", out / "idl", pkg, *idls)
        for gen in ("c", "introspection_c"):
            # The CLI writes msg/, srv/ and action/ straight under its output folder; the
            # generated code includes them as PKG/msg/..., as an ament build installs them.
            for kind_dir in (tmp / gen).iterdir():
                shutil.copytree(kind_dir, out / gen / pkg / kind_dir.name, dirs_exist_ok=True)
    write_type_list(out, packages)
    missing = [str(s) for pkg, d in packages.items() for k, n in interfaces(d)
               for s in c_sources(out, pkg, k, n) if not s.exists()]
    if missing:
        sys.exit("generate.py: expected outputs missing:\n" + "\n".join(missing))


def write_type_list(out, packages):
    from rosidl_parser.definition import Action, IdlLocator, Message, Service
    from rosidl_parser.parser import parse_idl_file
    lines = []
    for pkg, pkg_dir in packages.items():
        for kind, name in interfaces(pkg_dir):
            content = parse_idl_file(IdlLocator(out / "idl" / pkg, f"{kind}/{name}.idl")).content
            structs = [m for m in content.get_elements_of_type(Message)]
            for srv in content.get_elements_of_type(Service):
                structs += [srv.request_message, srv.response_message]
            for act in content.get_elements_of_type(Action):
                structs += [act.goal, act.result, act.feedback, act.send_goal_service.request_message,
                            act.send_goal_service.response_message,
                            act.get_result_service.request_message,
                            act.get_result_service.response_message, act.feedback_message]
            for m in structs:
                t = m.structure.namespaced_type
                lines.append(f"NBV_ROS2_TYPE({', '.join(t.namespaces)}, {t.name})")
    (out / "nbv_ros2_types.h").write_text(
        "// Generated by ros2/interfaces/generate.py: every structure on the wire.\n"
        + "\n".join(lines) + "\n")


def main(argv):
    listing = argv[:1] == ["--list"]
    if listing:
        argv = argv[1:]
    out = pathlib.Path(argv[0]).resolve()
    packages = dict(a.split("=", 1) for a in argv[1:])
    packages = {pkg: pathlib.Path(d).resolve() for pkg, d in packages.items()}
    if listing:
        for pkg, pkg_dir in packages.items():
            for kind, name in interfaces(pkg_dir):
                print("\n".join(str(s) for s in c_sources(out, pkg, kind, name)))
        print(out / "nbv_ros2_types.h")
    else:
        generate(out, packages)


if __name__ == "__main__":
    main(sys.argv[1:])
