"""Provenance of a run: what produced it, for the bag's metadata.

The product's version, the git revision of the source tree (with `-dirty` when
it has uncommitted changes), the installed package versions, the host and the
configuration. ROS-free; every part degrades to "unknown" rather than failing.
"""
from __future__ import annotations

import getpass
import platform
import socket
import subprocess
import sys
import time
from functools import lru_cache
from importlib import metadata
from pathlib import Path

SOURCE_DIR = Path(__file__).resolve().parent.parent


def git_revision(path=SOURCE_DIR) -> str:
    """HEAD of the git checkout holding path, '-dirty' appended if it has changes."""
    try:
        rev = subprocess.run(["git", "-C", str(path), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10)
        if rev.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "-C", str(path), "status", "--porcelain",
                                "--untracked-files=no"], capture_output=True, text=True, timeout=10)
        return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


@lru_cache(maxsize=1)
def package_versions() -> dict:
    """{distribution: version} of every installed Python distribution (the ROS wheels too)."""
    out = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name:
            out[name] = dist.version
    return dict(sorted(out.items(), key=lambda kv: kv[0].lower()))


def ros_package_versions(names=("tslip_vp", "tslip_vp_msgs")) -> dict:
    """Versions from the ament index's package.xml files (packages not on PyPI)."""
    import re
    out = {}
    try:
        from ament_index_python.packages import get_package_share_directory
    except ImportError:
        return out
    for name in names:
        try:
            xml = (Path(get_package_share_directory(name)) / "package.xml").read_text()
            m = re.search(r"<version>\s*([^<\s]+)\s*</version>", xml)
            out[name] = m.group(1) if m else "unknown"
        except Exception:  # not installed, unreadable: say so, never fail a recording
            out[name] = "unknown"
    return out


def provenance(config=None, config_file=None, extra=None) -> dict:
    """The provenance map a bag stores (JSON-serialisable)."""
    from . import __version__
    prov = {
        "product": "tslip_vp",
        "version": __version__,
        "git_revision": git_revision(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "host": {"hostname": socket.gethostname(), "user": _user(),
                 "platform": platform.platform(), "python": sys.version.split()[0]},
        "packages": package_versions(),
        "ros_packages": ros_package_versions(),
        "config": config,
    }
    if config_file is not None:
        prov["config_file"] = str(config_file)
    if extra:
        prov.update(extra)
    return prov


def _user() -> str:
    try:
        return getpass.getuser()
    except Exception:
        return "unknown"
