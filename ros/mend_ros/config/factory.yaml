# examples/factory.toml on the fake robot (scripts/fake_robot.py).
scenario: factory
frame: map
rate: 10.0
ready_timeout: 5.0
read_timeout: 3.0
objects:
  base: {topic: /fake/base/pose}                        # PoseStamped, type from the master
  cup: {topic: /fake/cup/pose, type: geometry_msgs/PoseStamped}
  block: {tf: fake/block}
  stone: {topic: /fake/stone/position, type: geometry_msgs/Point}
  cone: {topic: /fake/cone/pose}
ee: {topic: /fake/ee/pose}
user_inputs:
  empty: {topic: /fake/input/empty}
actions:
  move_base: /move_base
  pick: /pick
  place: /place
