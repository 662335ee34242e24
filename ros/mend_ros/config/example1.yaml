# examples/example1.toml on the fake robot (scripts/fake_robot.py); a real
# robot names its own topics, frames and servers here.
scenario: example1
frame: map
rate: 10.0            # readings per second: one step of mend's loop each
ready_timeout: 5.0    # s for every source and server to come up
read_timeout: 3.0     # s of silence from the base before the robot counts as gone
objects:
  robot: {tf: fake/robot}                                       # the base, from tf
  obs: {topic: /fake/obs/position, type: geometry_msgs/Point}   # a tracked obstacle
actions:
  move_base: /move_base
planner: /fake_robot/feasible   # repair asks it about each new transition
