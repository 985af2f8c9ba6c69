"""Bag size per hour at 512 Hz for each storage and compression `quad-record` can write.

A synthetic run of the suite's topics (osem, drive, damping/wrench and truth at 512 Hz,
plus the sparse topics at their rates, :func:`quad_msgs_tools.synth.synth_run`) is
written once uncompressed, then rewritten message for message with
:class:`quad_msgs_tools.bag.BagWriter` in every variant (MCAP: chunk compression none,
zstd, lz4; SQLite3: none, zstd per file). ``--bag DIR`` also measures an existing bag the
same way (e.g. the bag of a ``quad-bringup --rate 512`` run), so the figures can be
checked on real simulator data. Sizes are the storage file plus ``metadata.yaml``, extrapolated
linearly to one hour of log time; write and read times are wall times of the rewrite and
of one full pass of ``BagReader.batches`` (what ``quad-review`` does), single runs on a
shared machine (load average recorded).

Prints the figures and writes bench/results/bag_compression.json.

Usage: .venv/bin/python bench/bench_bag_size.py [--seconds 60] [--bag DIR] [--keep DIR]
"""

import argparse
import json
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

from quad_msgs_tools.bag import BagReader, BagWriter

VARIANTS = (("mcap", "none"), ("mcap", "zstd"), ("mcap", "lz4"),
            ("sqlite3", "none"), ("sqlite3", "zstd"))
RESULTS = Path(__file__).resolve().parent / "results" / "bag_compression.json"


def _size(bag):
    return sum(f.stat().st_size for f in Path(bag).iterdir() if f.is_file())


def _rewrite(src, dst, storage, compression):
    """Copy every message of ``src`` into a new bag; returns (n messages, wall s)."""
    t0 = time.perf_counter()
    n = 0
    with BagReader(src) as r:
        qos = r.offered_qos
        with BagWriter(dst, storage=storage, compression=compression) as w:
            for topic, info in r.topics.items():
                w.add_topic(topic, info.msgtype, qos.get(topic, ()))
            for topic, t_ns, data in r.messages(raw=True):
                w.write(topic, t_ns, data)
                n += 1
    return n, time.perf_counter() - t0


def _read_pass(bag):
    t0 = time.perf_counter()
    n = 0
    with BagReader(bag) as r:
        for block in r.batches():
            n += sum(len(raws) for _logs, raws in block.values())
    return n, time.perf_counter() - t0


def _measure(src, work, source):
    """Sizes and times of every variant rewritten from ``src``."""
    with BagReader(src) as r:
        span_s = (r.end_ns - r.start_ns) * 1e-9
        n_msgs = r.message_count
        per_topic = {t: i.count for t, i in r.topics.items()}
    rows = []
    for storage, comp in VARIANTS:
        dst = work / f"{storage}-{comp}"
        if dst.exists():
            shutil.rmtree(dst)
        n, t_write = _rewrite(src, dst, storage, comp)
        n_read, t_read = _read_pass(dst)
        assert n_read == n == n_msgs, (n_read, n, n_msgs)
        size = _size(dst)
        rows.append({"storage": storage, "compression": comp, "bytes": size,
                     "mb_per_hour": size / span_s * 3600 / 1e6,
                     "bytes_per_message": size / n, "write_s": t_write, "read_s": t_read})
    base = {r["storage"]: r["bytes"] for r in rows if r["compression"] == "none"}
    for r in rows:
        r["ratio_vs_uncompressed"] = base[r["storage"]] / r["bytes"]
    print(f"{n_msgs} messages over {span_s:.1f} s ({source['kind']})")
    print(f"{'storage':8} {'compression':11} {'MB/hour':>9} {'B/msg':>7} {'ratio':>6} "
          f"{'write s':>8} {'read s':>7}")
    for r in rows:
        print(f"{r['storage']:8} {r['compression']:11} {r['mb_per_hour']:9.0f} "
              f"{r['bytes_per_message']:7.1f} {r['ratio_vs_uncompressed']:6.2f} "
              f"{r['write_s']:8.2f} {r['read_s']:7.2f}")
    return {"source": source, "span_s": span_s, "messages": n_msgs,
            "messages_per_topic": per_topic, "variants": rows}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0,
                    help="length of the synthetic run [s] (default 60)")
    ap.add_argument("--rate", type=float, default=512.0, help="sample rate [Hz] (default 512)")
    ap.add_argument("--bag", help="also measure this recorded bag")
    ap.add_argument("--bag-label", default="", help="how that bag was made (kept in the JSON)")
    ap.add_argument("--keep", help="write the bags here and keep them")
    ap.add_argument("--out", default=str(RESULTS), help=f"results JSON (default {RESULTS})")
    a = ap.parse_args(argv)
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="bench-bag-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        from quad_msgs_tools.synth import synth_run
        src = work / "source"
        if src.exists():
            shutil.rmtree(src)
        synth_run(src, duration_s=a.seconds, fs=a.rate, storage="mcap")
        res = {"synthetic": _measure(src, work / "synth", {
                   "kind": "synth_run", "duration_s": a.seconds, "rate_hz": a.rate,
                   "topics": "osem, drive, damping/wrench, truth at the rate; events, states, "
                             "parameter events, diagnostics, metrics sparse"}),
               "recorded_bag": None}
        if a.bag:
            print()
            res["recorded_bag"] = _measure(Path(a.bag), work / "bag",
                                           {"kind": "bag", "path": str(a.bag),
                                            "label": a.bag_label})
        res["note"] = ("before = mcap/none (what quad-record wrote until issue 13); after = "
                       "mcap/zstd (its default now). Per hour = linear extrapolation of the "
                       "span. write_s/read_s: one run each, shared machine.")
        res["machine"] = {"platform": platform.platform(), "cpus": os.cpu_count(),
                          "loadavg": os.getloadavg()}
        out = Path(a.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(res, indent=2) + "\n")
        print(f"written {out}")
        return 0
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    raise SystemExit(main())
