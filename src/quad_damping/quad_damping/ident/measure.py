"""``quad-measure``: run a measurement campaign against a running suite and record it.

The suite (simulator or hardware bridge, damping node, supervisor) must be running. The
campaign is planned by :func:`quad_damping.ident.campaign.plan_campaign` (record length
from the measuring law's slowest ringdown, period from the frequency resolution the
closest damped modes need) and run through the damping node's parameters only:

1. the damping node must be active with damping enabled (bring-up activates it, the
   supervisor engages it); the measuring law (default ``velocity``) is switched in and given one ramp plus its
   settling time (skipped with ``--law keep``);
2. each record's ``excitation_*`` parameters are set in one call (the node validates
   them together and refuses with a reason); the node adds the excitation to its
   output, sends ``excitation`` start/end events, and the supervisor goes to MEASURING;
3. the next record starts when the node reports the end of the previous one;
4. the law in place before the campaign is restored.

An aborted injection (a supervisor trip, ``zero_output``, stale input), a refused
parameter or a silent node ends the campaign with exit 1 and the reason; Ctrl-C stops
the injection first. The bag (``--bag``) holds ``osem``, ``drive``, ``events``,
``supervisor/state`` and ``/diagnostics``: what ``quad-ident tf`` and ``quad-ident fit``
read. ``--plan`` prints the plan and exits without ROS.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

__all__ = ["main", "build_parser"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


def build_parser():
    """The command line of ``quad-measure``."""
    ap = argparse.ArgumentParser(prog="quad-measure", description=__doc__.splitlines()[0])
    ap.add_argument("--namespace", default="/quad", help="suspension namespace (default /quad)")
    ap.add_argument("--suspension", default="quad_aligo.yaml",
                    help="the suspension (YAML path or name in config/) the plan is made for")
    ap.add_argument("--rate", type=float, default=256.0, help="sample rate [Hz] (must be the node's)")
    ap.add_argument("--mode", choices=("sequential", "orthogonal"), default="sequential",
                    help="one DOF per record, or all DOFs at once on interleaved lines")
    ap.add_argument("--dofs", default="L,T,V,R,P,Y", help="DOFs to excite (comma separated)")
    ap.add_argument("--periods", type=int, default=3, help="measured periods per record (>= 2)")
    ap.add_argument("--period-s", type=float, default=None,
                    help="multisine period [s] (default from the resolution rule)")
    ap.add_argument("--band", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                    help="excitation band [Hz] (default 0.1 10)")
    ap.add_argument("--amplitude", type=float, default=1.0,
                    help="requested rms per DOF [N, N m]; capped by the node's drive budget")
    ap.add_argument("--budget-fraction", type=float, default=0.5,
                    help="share of output_limit_n the excitation may use (0-1)")
    ap.add_argument("--seed", type=int, default=0, help="phase seed of the first record")
    ap.add_argument("--law", default="velocity",
                    help="measuring law switched in for the campaign ('keep' = the running one)")
    ap.add_argument("--max-duration-s", type=float, default=1800.0,
                    help="refuse a plan longer than this [s]")
    ap.add_argument("--bag", default=None, help="record the campaign into this new bag directory")
    ap.add_argument("--use-sim-time", action="store_true",
                    help="follow /clock (a lockstep simulator)")
    ap.add_argument("--timeout-factor", type=float, default=3.0,
                    help="a record must end within factor x its length + 60 s wall")
    ap.add_argument("--plan", action="store_true", help="print the plan and exit (no ROS)")
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    return ap


def _plan(a):
    from quad_damping.ident.campaign import DEFAULT_BAND_HZ, MEASURING_LAW, plan_campaign
    law = MEASURING_LAW if a.law == "keep" else a.law
    return plan_campaign(a.suspension, fs=a.rate, law=law, mode=a.mode, periods=a.periods,
                         band_hz=tuple(a.band) if a.band else DEFAULT_BAND_HZ,
                         amplitude=a.amplitude, period_s=a.period_s,
                         dofs=tuple(d.strip() for d in a.dofs.split(",") if d.strip()),
                         max_duration_s=a.max_duration_s, seed=a.seed,
                         budget_fraction=a.budget_fraction)


class _Campaign:
    """The ROS side: parameter client, events, optional in-process recorder."""

    def __init__(self, a, plan, context):
        from rclpy.node import Node
        from rclpy.parameter import Parameter
        from rclpy.parameter_client import AsyncParameterClient
        from std_msgs.msg import String
        from quad_msgs_tools.conventions import TOPICS
        from quad_msgs_tools.node_runtime import event_qos
        self.a, self.plan = a, plan
        ns = "/" + a.namespace.strip("/") if a.namespace.strip("/") else "/"
        over = [Parameter("use_sim_time", value=True)] if a.use_sim_time else []
        self.node = Node("measure", namespace=ns, context=context, parameter_overrides=over)
        self.client = AsyncParameterClient(self.node, "damping")
        from lifecycle_msgs.srv import GetState
        self._GetState = GetState
        self.state_client = self.node.create_client(GetState, "damping/get_state")
        self.events = []
        self.node.create_subscription(String, TOPICS["events"], self._on_event, event_qos())
        self.recorder = None
        if a.bag:
            from quad_msgs_tools.recorder_node import RecorderNode
            # the reader history holds the whole campaign, as bring-up's recorder holds
            # its run: a recorder that falls behind (a loaded host, a lockstep run faster
            # than real time) catches up instead of losing what overflows a keep-last
            # history (at depth 2000 one lost a period's worth); memory grows only with
            # the actual lag (~0.4 kB per sample and topic)
            rec_over = [Parameter("bag_path", value=a.bag), Parameter("namespace", value=ns),
                        Parameter("topics", value=["osem", "drive", "events", "supervisor_state",
                                                   "diagnostics"]),
                        Parameter("qos_depth", value=min(
                            int(plan.duration_s * plan.fs) + 1024, 1 << 20))] + over
            self.recorder = RecorderNode(node_name="measure_recorder", namespace=ns,
                                         context=context, parameter_overrides=rec_over)

    def _on_event(self, msg):
        try:
            obj = json.loads(msg.data)
        except (ValueError, TypeError):
            return
        if isinstance(obj, dict) and obj.get("type") in ("excitation", "trip", "state"):
            self.events.append(obj)

    def nodes(self):
        return [self.node] + ([self.recorder] if self.recorder is not None else [])

    def lifecycle_state(self, ex, timeout_s=5.0):
        """The damping node's lifecycle state label ('active', ...), or None."""
        from quad_msgs_tools.node_runtime import spin_until_future
        if not self.state_client.service_is_ready():
            return None
        try:
            res = spin_until_future(ex, self.state_client.call_async(self._GetState.Request()),
                                    timeout_s)
        except TimeoutError:
            return None
        return None if res is None else res.current_state.label

    # ------------------------------------------------------------ parameters
    def get(self, ex, names, timeout_s=10.0):
        from quad_msgs_tools.node_runtime import spin_until_future
        fut = self.client.get_parameters(list(names))
        res = spin_until_future(ex, fut, timeout_s)
        from rclpy.parameter import parameter_value_to_python
        return {n: parameter_value_to_python(v) for n, v in zip(names, res.values)}

    def set(self, ex, params, timeout_s=10.0):
        """Set ``params`` on the damping node atomically (one on-set check of them all,
        so a record starts with every one of its settings); the refusal's reason or None."""
        from rclpy.parameter import Parameter
        from quad_msgs_tools.node_runtime import spin_until_future
        fut = self.client.set_parameters_atomically(
            [Parameter(k, value=v) for k, v in params.items()])
        res = spin_until_future(ex, fut, timeout_s)
        if not res.result.successful:
            return res.result.reason or "refused"
        return None


def _wait_event(ex, camp, pred, timeout_s, stop, since):
    """Spin until an event satisfying ``pred`` is among ``camp.events[since:]`` (it may
    have arrived already, while an earlier call was spinning); ``(event, index)`` or
    ``(None, since)``."""
    from quad_msgs_tools.node_runtime import spin_until
    found = []

    def check():
        for i in range(since, len(camp.events)):
            if pred(camp.events[i]):
                found.append((camp.events[i], i))
                return True
        return stop.is_set()
    spin_until(ex, check, timeout_s)
    return found[0] if found else (None, since)


def _run(a, plan, stop):
    from quad_msgs_tools.node_runtime import (init_context, make_executor, shutdown_context,
                                              spin_until)
    context = init_context(args=["quad-measure"], context=None)
    camp = _Campaign(a, plan, context)
    # the events executor: the in-process recorder keeps up with a lockstep run (a
    # reliable keep-last history loses what a lagging reader does not take in time)
    ex = make_executor("events", context=context)
    for n in camp.nodes():
        ex.add_node(n)
    result = {"plan": plan.to_json(), "bag": a.bag, "records": [], "ok": False}
    restore = None
    try:
        if not spin_until(ex, lambda: camp.client.services_are_ready() or stop.is_set(), 30.0):
            raise RuntimeError(f"no damping node answers at {camp.node.get_namespace()}/damping "
                               "(is the suite running in that namespace?)")
        # a managed node (bring-up configures and activates it) must be active first
        state = [None]

        def active():
            if stop.is_set():
                return True
            state[0] = camp.lifecycle_state(ex)
            if state[0] != "active":
                return False
            # the supervisor engages damping after its start delay (SAFE -> DAMPING)
            state[0] = "active, damping_enabled false (supervisor SAFE or TRIPPED?)"
            return bool(camp.get(ex, ["damping_enabled"])["damping_enabled"])
        if not spin_until(ex, active, 120.0, step_s=0.2) or stop.is_set():
            raise RuntimeError(f"the damping node is not ready to inject: {state[0]!r} after "
                               "120 s")
        if camp.recorder is not None:
            # the first record's first excited sample must be in the bag: recording is
            # live once osem and drive have both arrived (its osem subscription opens only
            # after drive is matched, so that no early drive is lost)
            def live():
                c = camp.recorder.counts
                return stop.is_set() or (sum(n for t, n in c.items() if t.endswith("/osem")) > 0
                                         and sum(n for t, n in c.items()
                                                 if t.endswith("/drive")) > 0)
            if not spin_until(ex, live, 60.0) or stop.is_set():
                raise RuntimeError(f"the recorder got no osem and drive within 60 s "
                                   f"(counts {camp.recorder.counts})")
        cur = camp.get(ex, ["sample_rate_hz", "control_law", "ramp_time_s", "output_limit_n"])
        if not math.isclose(float(cur["sample_rate_hz"]), plan.fs):
            raise RuntimeError(f"the damping node runs at {cur['sample_rate_hz']} Hz, the plan "
                               f"at {plan.fs} Hz (--rate)")
        result["output_limit_n"] = cur["output_limit_n"]
        if a.law != "keep" and cur["control_law"] != a.law:
            reason = camp.set(ex, {"control_law": a.law})
            if reason:
                raise RuntimeError(f"cannot switch to the measuring law {a.law!r}: {reason}")
            restore = cur["control_law"]
            # the fade, then the slowest ringdown of the new loop (node time)
            wait = float(cur["ramp_time_s"]) + plan.reasoning["settle_s"]
            _log(a, f"measuring law {a.law!r} in; waiting {wait:.0f} s (node clock)")
            t0 = camp.node.get_clock().now().nanoseconds
            spin_until(ex, lambda: stop.is_set() or
                       camp.node.get_clock().now().nanoseconds - t0 >= wait * 1e9,
                       wait * a.timeout_factor + 60.0)
        for i, rec in enumerate(plan.records):
            if stop.is_set():
                raise RuntimeError(f"stopped ({stop.reason})")
            _log(a, f"record {i + 1}/{len(plan.records)}: {rec['excitation_dofs']} "
                    f"({(rec['excitation_settle_periods'] + rec['excitation_periods']) * rec['excitation_period_s']:.0f} s)")
            since = len(camp.events)       # before the set: its events may come during it
            reason = camp.set(ex, rec)
            if reason:
                raise RuntimeError(f"record {i + 1} refused by the damping node: {reason}")
            length = (rec["excitation_settle_periods"] + rec["excitation_periods"]) * \
                rec["excitation_period_s"]
            start, i_start = _wait_event(ex, camp, lambda e: e.get("type") == "excitation"
                                         and e.get("state") == "start", 30.0, stop, since)
            if start is None:
                raise RuntimeError(f"record {i + 1}: the damping node sent no start event "
                                   "(is it active and receiving osem?)")
            end, _ = _wait_event(ex, camp, lambda e: e.get("type") == "excitation" and
                                 e.get("state") in ("end", "aborted"),
                                 length * a.timeout_factor + 60.0, stop, i_start + 1)
            if end is None:
                raise RuntimeError(f"record {i + 1} did not end within "
                                   f"{length * a.timeout_factor + 60.0:.0f} s wall")
            result["records"].append({"dofs": rec["excitation_dofs"], "t_start": start.get("t"),
                                      "t_end": end.get("t"), "state": end.get("state"),
                                      "scale": start.get("scale"), "capped": start.get("capped")})
            if end.get("state") != "end":
                raise RuntimeError(f"record {i + 1} aborted by the damping node: "
                                   f"{end.get('reason', 'no reason given')}")
        result["ok"] = True
    except (RuntimeError, TimeoutError) as exc:
        result["error"] = str(exc)
        try:       # leave nothing injecting
            camp.set(ex, {"excitation": "off"}, timeout_s=5.0)
        except Exception:  # noqa: BLE001 -- best effort on the way out
            pass
    finally:
        if restore is not None:
            try:
                reason = camp.set(ex, {"control_law": restore}, timeout_s=10.0)
                result["restored_law"] = restore if reason is None else f"FAILED: {reason}"
            except Exception as exc:  # noqa: BLE001
                result["restored_law"] = f"FAILED: {exc}"
        if camp.recorder is not None:
            camp.recorder.on_shutdown()
            result["recorded"] = camp.recorder.n_written
            if camp.recorder.write_error:
                result["ok"] = False
                result["error"] = f"recording failed: {camp.recorder.write_error}"
        shutdown_context(ex, camp.nodes(), context)
    return result


def _log(a, text):
    print(f"[quad-measure] {text}", file=sys.stderr, flush=True)


def main(argv=None):
    """Console script ``quad-measure``; returns the exit code (0 ok, 1 failed, 2 usage)."""
    a = build_parser().parse_args(sys.argv[1:] if argv is None else argv)
    try:
        plan = _plan(a)
    except (ValueError, OSError) as exc:
        print(f"quad-measure: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if a.plan:
        print(json.dumps(plan.to_json(), indent=2) if a.json else
              f"{len(plan.records)} record(s), period {plan.period_s:g} s, "
              f"{plan.settle_periods} settle + {plan.periods} measured periods each, "
              f"{plan.duration_s:.0f} s in all (law {plan.law}; slowest 1/e "
              f"{plan.reasoning['tau_max_s']:.1f} s, closest modes "
              f"{plan.reasoning['gap_hz'] * 1e3:.1f} mHz apart)")
        return EXIT_OK
    from quad_msgs_tools.node_runtime import StopFlag, install_signal_handlers
    stop = StopFlag()
    install_signal_handlers(stop)
    t0 = time.monotonic()
    res = _run(a, plan, stop)
    res["wall_s"] = time.monotonic() - t0
    if a.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"quad-measure: {'OK' if res['ok'] else 'FAILED'}: {len(res['records'])} of "
              f"{len(plan.records)} record(s)" + (f" -> {a.bag}" if a.bag else "")
              + (f"; {res['error']}" if res.get("error") else ""))
    return EXIT_OK if res["ok"] else EXIT_FAILED


if __name__ == "__main__":
    raise SystemExit(main())
