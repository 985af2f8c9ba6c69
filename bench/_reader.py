"""A foreign reader of the suite's per-sample topics, for bench_realtime_suite.py's rows.

``python bench/_reader.py DOMAIN NAMESPACE KIND SECONDS``: subscribes ``osem`` and
``drive`` in ``NAMESPACE`` and counts the messages for ``SECONDS`` (or until SIGINT/
SIGTERM), then prints one JSON line (messages, CPU seconds). ``KIND``:

* ``intake``: ``node_runtime.SampleIntake`` every 50 ms (a reader that takes its
  messages cheaply);
* ``echo``: one callback per message on rclpy's SingleThreadedExecutor, each message
  deserialized (what ``ros2 topic echo`` or a lab's own rclpy script costs).
"""

import json
import signal
import sys
import time


def main(argv):
    dom, ns, kind, seconds = int(argv[0]), argv[1], argv[2], float(argv[3])
    import rclpy
    from sensor_msgs.msg import JointState
    from quad_msgs_tools.node_runtime import SampleIntake, init_context, make_executor, sample_qos
    ctx = rclpy.Context()
    init_context(args=[], domain_id=dom, context=ctx)
    node = rclpy.create_node(f"bench_reader_{kind}", namespace=ns, context=ctx)
    n = [0]
    stop = [False]
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.__setitem__(0, True))
    if kind == "intake":
        intake = SampleIntake(node, 0.05)
        for topic in ("osem", "drive"):
            intake.subscribe(JointState, topic, lambda raw, rx: n.__setitem__(0, n[0] + 1),
                             sample_qos(1000))
    elif kind == "echo":
        for topic in ("osem", "drive"):
            node.create_subscription(JointState, topic,
                                     lambda msg: n.__setitem__(0, n[0] + len(msg.name) // 6),
                                     sample_qos(1000))
    else:
        raise SystemExit(f"unknown reader kind {kind!r}")
    ex = make_executor("events" if kind == "intake" else "single", context=ctx)
    ex.add_node(node)
    t0, c0 = time.monotonic(), time.process_time()
    while not stop[0] and time.monotonic() - t0 < seconds:
        ex.spin_once(timeout_sec=0.05)
    print(json.dumps({"kind": kind, "messages": n[0],
                      "cpu_s": round(time.process_time() - c0, 3),
                      "wall_s": round(time.monotonic() - t0, 3)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
