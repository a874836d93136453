#!/usr/bin/env python3
"""Reads a grains recording with independent readers only (mcap, pyarrow, duckdb) and checks it:
every channel and its message count from the MCAP summary, gapless sequence numbers, the Parquet
files readable by pyarrow and duckdb, and the positions of frame K in particles.parquet equal to
the MCAP payload of that frame. Prints one line per check; exits non-zero on a mismatch.

    python recorder/python/check_recording.py recordings/<run_id> [--frame K]
"""

import argparse
import sys

import duckdb
import pyarrow as pa
import pyarrow.parquet as pq
from mcap.reader import make_reader


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--frame", type=int, default=3)
    a = ap.parse_args()
    ok = True
    frames = {}
    seqs = {}
    with open(f"{a.dir}/run.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        counts = summary.statistics.channel_message_counts
        for cid, ch in sorted(summary.channels.items(), key=lambda kv: kv[1].topic):
            print(f"channel {ch.topic} encoding {ch.message_encoding} messages {counts.get(cid, 0)}")
        for schema, channel, message in reader.iter_messages():
            r = pa.ipc.open_stream(message.data)
            meta = r.schema.metadata
            seq = int(meta[b"grains.seq"])
            seqs.setdefault(channel.topic, []).append(seq)
            if channel.topic.endswith("/frame/particles"):
                frames[seq] = r.read_next_batch()
    for topic, s in sorted(seqs.items()):
        gapless = sorted(s) == list(range(len(s)))
        ok &= gapless
        print(f"seq {topic}: {len(s)} messages, gapless {gapless}")
    t = pq.read_table(f"{a.dir}/particles.parquet")
    n_groups = pq.ParquetFile(f"{a.dir}/particles.parquet").num_row_groups
    print(f"particles.parquet rows {t.num_rows} row_groups {n_groups} frames {len(frames)}")
    ok &= n_groups == len(frames)
    rows = duckdb.sql(f"select count(*), count(distinct seq) from '{a.dir}/particles.parquet'").fetchall()[0]
    print(f"duckdb particles rows {rows[0]} frames {rows[1]}")
    ok &= rows[1] == len(frames)
    contacts = duckdb.sql(f"select count(*) from '{a.dir}/contacts.parquet'").fetchall()[0][0]
    print(f"duckdb contacts rows {contacts}")
    k = a.frame
    frame = frames[k]
    sel = t.filter(pa.compute.equal(t["seq"], k))
    for col in ("id", "pos_x", "pos_y", "pos_z", "vel_x"):
        same = sel[col].to_pylist() == frame.column(col).to_pylist()
        ok &= same
        print(f"frame {k} {col} parquet == mcap: {same}")
    print("recording ok" if ok else "recording MISMATCH")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
