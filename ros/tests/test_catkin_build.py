"""mend_ros builds in a catkin workspace, and catkin's message classes are
the ones mend_ros.msggen generates without catkin (same MD5 sums), so a
robot built with catkin talks to a node that generated its own."""

import os
import shutil
import subprocess

import pytest
from conftest import PKG

SYSTEM_PYTHON = "/usr/bin/python3"
MD5 = ("from mend_ros.msg import ManipulationAction, ManipulationActionGoal, ManipulationActionResult;"
       "from mend_ros.srv import Feasible;"
       "print(ManipulationAction._md5sum, ManipulationActionGoal._md5sum, ManipulationActionResult._md5sum,"
       " Feasible._md5sum, ManipulationAction.__module__)")


def test_catkin_builds_the_package_with_the_classes_msggen_makes(tmp_path):
    if not (shutil.which("catkin_make") and shutil.which("cmake") and os.path.exists(SYSTEM_PYTHON)):
        pytest.skip("catkin_make or cmake is not installed (Debian: catkin, ros-message-generation, cmake)")
    ws = tmp_path / "ws"
    (ws / "src").mkdir(parents=True)
    os.symlink(PKG, ws / "src" / "mend_ros")
    # Debian's python has catkin_pkg; a pyenv or venv python first in PATH may not.
    env = dict(os.environ, PATH="/usr/bin:" + os.environ.get("PATH", ""))
    r = subprocess.run(["catkin_make", "-C", str(ws), "-DCATKIN_ENABLE_TESTING=OFF", f"-DPYTHON_EXECUTABLE={SYSTEM_PYTHON}"],
                       cwd=ws, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    devel = ws / "devel" / "lib" / "python3" / "dist-packages"
    built = subprocess.run([SYSTEM_PYTHON, "-c", MD5], env=dict(env, PYTHONPATH=str(devel)), capture_output=True,
                           text=True, check=True).stdout.split()
    assert built[-1].startswith("mend_ros.msg."), built
    ours = subprocess.run(
        [SYSTEM_PYTHON, "-c", "import mend_ros.msggen as g; g.ensure();" + MD5],
        env=dict(env, PYTHONPATH=os.path.join(PKG, "src"), MEND_ROS_MSG_CACHE=str(tmp_path / "msgs")),
        capture_output=True, text=True, check=True).stdout.split()
    assert built[:4] == ours[:4]
