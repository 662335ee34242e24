#!/usr/bin/env python3
"""Records std_msgs/String topics to a JSON-lines file, one line per
message: {"topic", "data"}. Writes "ready" to stdout once subscribed.

    ros_recorder.py OUT.jsonl TOPIC...
"""

import json
import sys
import threading

import rospy
from std_msgs.msg import String


def main():
    out, topics = sys.argv[1], sys.argv[2:]
    rospy.init_node("recorder", anonymous=True)
    lock = threading.Lock()
    f = open(out, "a", buffering=1)

    def on(msg, topic):
        with lock:
            f.write(json.dumps({"topic": topic, "data": msg.data}) + "\n")

    for t in topics:
        rospy.Subscriber(t, String, on, callback_args=t, queue_size=1000)
    print("ready", flush=True)
    rospy.spin()


if __name__ == "__main__":
    main()
