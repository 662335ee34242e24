"""mend on ROS 1: the node's logic (mapping, the RosRobot adapter, event
publishing) and the fake robot's world, importable without a ROS master so
that they can be unit-tested.

`mend_ros.msg` / `mend_ros.srv` (the Manipulation action, the Feasible
service) come from catkin's message generation in a catkin workspace, or
from `mend_ros.msggen.ensure()` without one; either way they land in
another directory named `mend_ros`, which `extend_path` joins to this
package.
"""

import pkgutil

__path__ = pkgutil.extend_path(__path__, __name__)
