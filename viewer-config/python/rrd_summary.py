"""Summarise a grains .rrd file with the Rerun SDK's own reader (rerun-sdk 0.36.3,
`rerun.experimental.RrdReader`), independently of the Rust bridge that wrote it.

Prints one JSON object:
  entities:  {entity path: {step: value}} for /particles (point count and the sum of all
             coordinates, radii and colour bytes) and every Scalars entity (the value);
  static:    entity paths logged statically (run description, box, colour bar);
  views:     display names of the views in the blueprint store(s);
  analysis_messages (with --mcap FILE): messages per analysis topic in the MCAP recording, read
             with the `mcap` package.
"""

import argparse
import json
import math

from rerun.experimental import RrdReader


def summarise(path):
    reader = RrdReader(path)
    entities, static = {}, set()
    for chunk in reader.stream() if reader.recordings() else []:
        b = chunk.to_record_batch()
        names = b.schema.names
        if chunk.is_static:
            static.add(chunk.entity_path)
            continue
        if "step" not in names:
            continue
        steps = b.column("step").to_pylist()
        out = entities.setdefault(chunk.entity_path, {})
        if "Points3D:positions" in names:
            pos = b.column("Points3D:positions").to_pylist()
            radii = b.column("Points3D:radii").to_pylist()
            colours = b.column("Points3D:colors").to_pylist()
            for s, p, r, c in zip(steps, pos, radii, colours):
                total = sum(math.fsum(x) for x in p) + math.fsum(r) + sum(c)
                out[str(s)] = [len(p), total]
        elif "Scalars:scalars" in names:
            for s, v in zip(steps, b.column("Scalars:scalars").to_pylist()):
                out[str(s)] = v[0]
    views = []
    for bp in reader.blueprints():
        for chunk in reader.stream(store=bp):
            b = chunk.to_record_batch()
            for n in b.schema.names:
                if n.endswith(":display_name"):
                    views += [v[0] if isinstance(v, list) else v for v in b.column(n).to_pylist()]
    return {"entities": entities, "static": sorted(static), "views": sorted(views)}


def count_mcap(path):
    from mcap.reader import make_reader

    counts = {}
    with open(path, "rb") as f:
        for _schema, channel, _msg in make_reader(f).iter_messages():
            if "/analysis/" in channel.topic:
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rrd")
    ap.add_argument("--mcap", help="also count the analysis messages of this MCAP recording")
    a = ap.parse_args()
    s = summarise(a.rrd)
    if a.mcap:
        s["analysis_messages"] = count_mcap(a.mcap)
    print(json.dumps(s))


if __name__ == "__main__":
    main()
