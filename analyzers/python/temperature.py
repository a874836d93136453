#!/usr/bin/env python3
"""A non-Rust analyzer: subscribes to grains particle frames over zenoh and prints the granular
temperature of each frame, T = sum |v - <v>|^2 / (3N).

It needs only eclipse-zenoh and pyarrow: every grains message is one Arrow IPC stream whose schema
metadata carries the header (grains.run_id, grains.seq, grains.step, grains.time, ...).

    python analyzers/python/temperature.py --connect tcp/127.0.0.1:7447 --run '*'

Multicast scouting stays off; it connects only where it is told to.
"""

import argparse
import json
import sys
import threading

import pyarrow as pa
import zenoh


def temperature(batch: pa.RecordBatch) -> float:
    n = batch.num_rows
    total = 0.0
    for axis in ("x", "y", "z"):
        v = batch.column(f"vel_{axis}").to_pylist()
        mean = sum(v) / n
        total += sum((x - mean) ** 2 for x in v)
    return total / (3.0 * n)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--connect", default="tcp/127.0.0.1:7447", help="zenoh endpoint of the run")
    ap.add_argument("--run", default="*", help="run id, or * for every run")
    ap.add_argument("--count", type=int, default=0, help="exit after this many frames (0: at run/end)")
    ap.add_argument("--timeout", type=float, default=60.0, help="give up after this many seconds")
    args = ap.parse_args()

    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("connect/endpoints", json.dumps([args.connect]))
    done = threading.Event()
    # zenoh calls the two callbacks from different threads: one lock for state and output.
    lock = threading.Lock()
    state = {"frames": 0, "last_seq": {}, "expected": None}

    def check_done() -> None:
        if args.count and state["frames"] >= args.count:
            done.set()
        # Topics are independent: run/end may arrive before the last frames it counts.
        if not args.count and state["expected"] is not None and state["frames"] >= state["expected"]:
            done.set()

    def on_frame(sample: zenoh.Sample) -> None:
        reader = pa.ipc.open_stream(sample.payload.to_bytes())
        meta = {k.decode(): v.decode() for k, v in reader.schema.metadata.items()}
        batch = reader.read_next_batch()
        seq = int(meta["grains.seq"])
        run = meta["grains.run_id"]
        t = temperature(batch)
        with lock:
            prev = state["last_seq"].get(run)
            if prev is not None and seq != prev + 1:
                print(f"{run}: {seq - prev - 1} frames skipped", flush=True)
            state["last_seq"][run] = seq
            print(f"run {run} seq {seq} step {meta['grains.step']} t {float(meta['grains.time']):.6e} "
                  f"N {batch.num_rows} T {t:.9e}", flush=True)
            state["frames"] += 1
            check_done()

    def on_end(sample: zenoh.Sample) -> None:
        reader = pa.ipc.open_stream(sample.payload.to_bytes())
        status = reader.schema.metadata.get(b"grains.status", b"?").decode()
        counts = reader.read_next_batch().to_pydict()
        frames = dict(zip(counts["stream"], counts["messages"])).get("frame/particles", 0)
        with lock:
            print(f"run/end {status}", flush=True)
            state["expected"] = frames
            check_done()

    with zenoh.open(conf) as session:
        session.declare_subscriber(f"grains/{args.run}/frame/particles", on_frame)
        session.declare_subscriber(f"grains/{args.run}/run/end", on_end)
        if not done.wait(args.timeout):
            print(f"timeout after {args.timeout} s with {state['frames']} frames", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
