"""Prints where Debian's python3 finds packages installed under the prefix argv[1]."""
import sys
import sysconfig

prefix = sys.argv[1].rstrip("/") or "/"
schemes = sysconfig.get_scheme_names()
if prefix == "/usr/local" and "posix_local" in schemes:
    print(sysconfig.get_path("platlib", "posix_local", {"platbase": "/usr", "base": "/usr"}))
elif prefix == "/usr" and "deb_system" in schemes:
    print(sysconfig.get_path("platlib", "deb_system", {"platbase": "/usr", "base": "/usr"}))
else:
    print(sysconfig.get_path("platlib", "posix_prefix", {"platbase": prefix, "base": prefix}))
