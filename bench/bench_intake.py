"""CPU a receiving process spends per per-sample message: executor callbacks vs block-wise intake.

A publisher process sends ``--count`` raw ``sensor_msgs/JointState`` messages (six channels,
as ``osem``) at ``--rate`` Hz on its own wall-clock grid; a receiver process takes them
in one of three ways and reports its own CPU time (``time.process_time``: every thread
of the process, Fast DDS's receive threads included) over the messages it got:

* ``events``: one raw subscription callback per message, EventsExecutor (the suite's
  default executor);
* ``single``: the same with rclpy's SingleThreadedExecutor;
* ``intake``: ``quad_msgs_tools.node_runtime.SampleIntake`` with a 20 ms period (the
  supervisor's and the recorder's realtime intake): the messages wait in the reader's
  history and a timer takes them in blocks.

The handler does nothing, so the figures are the cost of getting a message into Python.
Each mode runs ``--rounds`` times, interleaved; the JSON has every round.

    .venv/bin/python bench/bench_intake.py [--rate 2048] [--count 20000] [--rounds 3]
"""

import argparse
import json
import multiprocessing as mp
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODES = ("events", "single", "intake")


def _publisher(dom, count, rate, ready, done):
    import rclpy
    from sensor_msgs.msg import JointState
    from quad_msgs_tools.node_runtime import init_context, sample_qos
    ctx = rclpy.Context()
    init_context(args=[], domain_id=dom, context=ctx)
    node = rclpy.create_node("bench_intake_pub", context=ctx)
    pub = node.create_publisher(JointState, "osem", sample_qos(count))
    ready.wait(30)
    t_end = time.monotonic() + 10
    while pub.get_subscription_count() < 1 and time.monotonic() < t_end:
        time.sleep(0.01)
    time.sleep(0.5)
    msg = JointState()
    msg.name = ["F1", "F2", "F3", "LF", "RT", "SD"]
    msg.position = [0.0] * 6
    t0 = time.monotonic()
    for k in range(count):
        msg.header.stamp.sec, ns = divmod(int(k * 1e9 / rate), 10**9)
        msg.header.stamp.nanosec = ns
        pub.publish(msg)
        dt = t0 + (k + 1) / rate - time.monotonic()
        if dt > 0:
            time.sleep(dt)
    done.wait(60)
    node.destroy_node()
    ctx.try_shutdown()


def _receiver(mode, dom, count, ready, done, out):
    import rclpy
    from sensor_msgs.msg import JointState
    from quad_msgs_tools.node_runtime import SampleIntake, init_context, make_executor, sample_qos
    ctx = rclpy.Context()
    init_context(args=[], domain_id=dom, context=ctx)
    ex = make_executor("single" if mode == "single" else "events", context=ctx)
    node = rclpy.create_node("bench_intake_rx", context=ctx)
    got = [0]

    def handler(_raw, _received_ns):
        got[0] += 1
    intake = SampleIntake(node, 0.02 if mode == "intake" else None)
    intake.subscribe(JointState, "osem", handler, sample_qos(count))
    ex.add_node(node)
    ready.set()
    while got[0] == 0:                     # the clock starts with the first message
        ex.spin_once(timeout_sec=0.01)
    c0, t0 = time.process_time(), time.monotonic()
    n0 = got[0]
    while got[0] < count and time.monotonic() - t0 < 120:
        ex.spin_once(timeout_sec=0.05)
    cpu, wall = time.process_time() - c0, time.monotonic() - t0
    n = got[0] - n0
    done.set()
    intake.destroy()
    node.destroy_node()
    ctx.try_shutdown()
    out.put({"mode": mode, "received": got[0], "measured": n, "cpu_s": round(cpu, 4),
             "wall_s": round(wall, 3), "cpu_us_per_msg": round(cpu / max(n, 1) * 1e6, 2)})


def run_one(mode, dom, count, rate):
    mpc = mp.get_context("spawn")
    ready, done, out = mpc.Event(), mpc.Event(), mpc.Queue()
    rx = mpc.Process(target=_receiver, args=(mode, dom, count, ready, done, out))
    tx = mpc.Process(target=_publisher, args=(dom, count, rate, ready, done))
    rx.start()
    tx.start()
    try:
        res = out.get(timeout=300)
    finally:
        done.set()
        for p in (rx, tx):
            p.join(30)
            if p.is_alive():
                p.kill()
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=2048.0,
                    help="messages per second (the recorder takes 4 topics x 512 Hz)")
    ap.add_argument("--count", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "intake.json"))
    a = ap.parse_args(argv)
    from quad_msgs_tools.ros_testing import unique_domain_id
    dom = unique_domain_id(41)
    rounds = []
    for r in range(a.rounds):
        for mode in MODES:
            res = run_one(mode, dom, a.count, a.rate)
            rounds.append({"round": r, **res})
            print(f"round {r} {mode:7s}: {res['cpu_us_per_msg']:6.1f} us CPU per message "
                  f"({res['measured']} messages in {res['wall_s']:.1f} s)", flush=True)
    summary = {}
    for mode in MODES:
        v = sorted(x["cpu_us_per_msg"] for x in rounds if x["mode"] == mode)
        summary[mode] = {"median_us": v[len(v) // 2], "min_us": v[0], "max_us": v[-1]}
        print(f"{mode:7s}: median {v[len(v) // 2]:.1f} us per message (range {v[0]:.1f}-{v[-1]:.1f})")
    doc = {"machine": {"cpus": os.cpu_count(), "loadavg_start": list(os.getloadavg())},
           "settings": {"rate_hz": a.rate, "count": a.count, "rounds": a.rounds},
           "summary": summary, "rounds": rounds}
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
