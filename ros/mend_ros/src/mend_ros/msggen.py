"""Python message classes for mend_ros' action and service, without catkin.

In a catkin workspace `add_action_files` / `add_service_files` generate
`mend_ros.msg` and `mend_ros.srv` at build time. Debian's ROS packages have
no catkin workspace to put them in, so the nodes call `ensure()` at start:
it expands `action/Manipulation.action` with actionlib_msgs' own
`genaction.py` and runs genpy (the generator catkin runs) on the result,
into a cache directory keyed by the definitions' digest. The same tools
produce the same classes and MD5 sums as a catkin build, so a C++ or catkin
robot built from this package's files interoperates.
"""

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

import mend_ros

PACKAGE = "mend_ros"
HERE = os.path.dirname(os.path.abspath(__file__))
# ros/mend_ros/src/mend_ros -> ros/mend_ros
PACKAGE_DIR = os.path.dirname(os.path.dirname(HERE))
ACTIONS = ["Manipulation.action"]
SERVICES = ["Feasible.srv"]
GENACTION = "/usr/lib/actionlib_msgs/genaction.py"


class MsgGenError(RuntimeError):
    pass


def _definitions():
    files = [os.path.join(PACKAGE_DIR, "action", a) for a in ACTIONS]
    files += [os.path.join(PACKAGE_DIR, "srv", s) for s in SERVICES]
    return files


def _digest(files):
    h = hashlib.sha256()
    for f in files:
        with open(f, "rb") as fh:
            h.update(os.path.basename(f).encode() + b"\0" + fh.read() + b"\0")
    return h.hexdigest()[:16]


def _share(pkg):
    """The msg directory of an installed message package."""
    try:
        import rospkg

        return os.path.join(rospkg.RosPack().get_path(pkg), "msg")
    except Exception:  # rospkg absent or the package not on its path
        path = os.path.join("/usr/share", pkg, "msg")
        if os.path.isdir(path):
            return path
        raise MsgGenError(f"message package {pkg} not found (install ros-{pkg.replace('_', '-')})")


def _generate(out):
    import genpy.generate_initpy
    import genpy.generator

    files = _definitions()
    msg_src = os.path.join(out, "defs", "msg")
    os.makedirs(msg_src)
    genaction = GENACTION if os.path.exists(GENACTION) else shutil.which("genaction.py")
    if not genaction:
        raise MsgGenError(f"{GENACTION} not found (it comes with ros-actionlib-msgs)")
    for a in (f for f in files if f.endswith(".action")):
        # genaction.py FILE -o OUT writes the seven .msg of an action. It
        # exits 0 even when it refuses a file, so its output is checked.
        r = subprocess.run([sys.executable, genaction, a, "-o", msg_src], capture_output=True, text=True)
        name = os.path.basename(a)[: -len(".action")]
        if r.returncode != 0 or not os.path.exists(os.path.join(msg_src, name + "ActionFeedback.msg")):
            raise MsgGenError(f"genaction.py {a}: {r.stderr.strip() or r.stdout.strip()}")
    search = {PACKAGE: [msg_src]}
    for dep in ("std_msgs", "actionlib_msgs", "geometry_msgs"):
        search[dep] = [_share(dep)]
    pkg_out = os.path.join(out, PACKAGE)
    msgs = sorted(os.path.join(msg_src, f) for f in os.listdir(msg_src))
    if genpy.generator.MsgGenerator().generate_messages(PACKAGE, msgs, os.path.join(pkg_out, "msg"), search) != 0:
        raise MsgGenError("genpy failed on " + ", ".join(msgs))
    srvs = [f for f in files if f.endswith(".srv")]
    if genpy.generator.SrvGenerator().generate_messages(PACKAGE, srvs, os.path.join(pkg_out, "srv"), search) != 0:
        raise MsgGenError("genpy failed on " + ", ".join(srvs))
    genpy.generate_initpy.write_modules(os.path.join(pkg_out, "msg"))
    genpy.generate_initpy.write_modules(os.path.join(pkg_out, "srv"))


def _join(root):
    if root not in sys.path:
        sys.path.append(root)
    extra = os.path.join(root, PACKAGE)
    if extra not in mend_ros.__path__:
        mend_ros.__path__.append(extra)


def ensure(cache=None):
    """Makes `mend_ros.msg` and `mend_ros.srv` importable; returns where
    they come from. A catkin build's classes are used when present."""
    try:
        from mend_ros.msg import ManipulationAction  # noqa: F401
        from mend_ros.srv import Feasible  # noqa: F401

        return os.path.dirname(sys.modules["mend_ros.msg"].__file__)
    except ImportError:
        pass
    files = _definitions()
    cache = cache or os.environ.get("MEND_ROS_MSG_CACHE") or os.path.join(
        os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "mend_ros_msgs"
    )
    root = os.path.join(cache, _digest(files))
    if not os.path.isdir(os.path.join(root, PACKAGE, "srv")):
        os.makedirs(cache, exist_ok=True)
        # Generated aside and renamed into place, so that two nodes starting
        # together never import a half-written directory.
        tmp = tempfile.mkdtemp(prefix=".gen-", dir=cache)
        try:
            _generate(tmp)
            try:
                os.rename(tmp, root)
            except OSError:
                if not os.path.isdir(os.path.join(root, PACKAGE, "srv")):
                    raise
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    _join(root)
    from mend_ros.msg import ManipulationAction  # noqa: F401,F811
    from mend_ros.srv import Feasible  # noqa: F401,F811

    return os.path.join(root, PACKAGE)
