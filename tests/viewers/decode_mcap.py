#!/usr/bin/env python3
"""Decode every message of a taskgram MCAP file the way Foxglove does.

Foxglove decodes protobuf channels from the schema alone: each schema must be
a self-contained FileDescriptorSet naming the message. This script reads the
file with the `mcap` package and decodes every message of every channel with
`mcap-protobuf-support`, which builds its message classes from those schemas
and nothing else. It fails when a channel has no message, when a schema does
not decode, or when the decoded messages lack what a taskgram recording
promises (frames on /tf, a trace on /taskgram/events matching /log).

    pip install mcap==1.6.0 mcap-protobuf-support==0.6.0
    python3 tests/viewers/decode_mcap.py run.mcap

Run by hand (see tests/viewers/README.md); CI does not install these packages.
"""

import argparse
import collections
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mcap")
    args = parser.parse_args()

    failures = []
    with open(args.mcap, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        if summary is None:
            print(f"{args.mcap}: no summary section", file=sys.stderr)
            return 1
        schemas = {s.id: s for s in summary.schemas.values()}
        counts = collections.Counter()
        first = {}
        events, logs = [], []
        frames = set()
        deleted = set()
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            first.setdefault(channel.topic, (schema.name, decoded))
            if channel.topic == "/tf":
                frames.update(
                    (t.parent_frame_id, t.child_frame_id) for t in decoded.transforms
                )
            elif channel.topic == "/scene":
                deleted.update(d.id for d in decoded.deletions)
            elif channel.topic == "/taskgram/events":
                events.append((decoded.tick, decoded.label))
            elif channel.topic == "/log":
                logs.append(decoded.message.split(":")[0])

        print(f"{args.mcap}: {sum(counts.values())} messages decoded")
        print(f"{'topic':<34} {'schema':<26} {'encoding':<9} messages")
        for channel in sorted(summary.channels.values(), key=lambda c: c.id):
            schema = schemas.get(channel.schema_id)
            name = schema.name if schema else "(none)"
            encoding = schema.encoding if schema else "-"
            n = counts[channel.topic]
            print(f"{channel.topic:<34} {name:<26} {encoding:<9} {n}")
            if n == 0:
                failures.append(f"`{channel.topic}` has no decodable message")
            if encoding != "protobuf":
                failures.append(f"`{channel.topic}` schema is {encoding}, not protobuf")

        for parent, child in sorted(frames):
            if parent != "world":
                failures.append(f"/tf frame `{child}` has parent `{parent}`, not world")
        print(f"/tf frames: {', '.join(sorted(c for _, c in frames))}")
        _, scene = first.get("/scene", (None, None))
        if scene is not None:
            ids = [e.id for e in scene.entities]
            shapes = sum(
                len(e.cubes) + len(e.spheres) + len(e.cylinders) + len(e.triangles)
                for e in scene.entities
            )
            print(f"/scene: {len(ids)} entities, {shapes} primitives; deleted: {sorted(deleted)}")
            # A body removed from the world (a `remove` fault) is deleted instead.
            missing = [i for i in ids if i not in {c for _, c in frames} | deleted]
            if missing:
                failures.append(f"/scene entities without a /tf frame: {missing}")
        trace = [label for _, label in events]
        print(f"trace (/taskgram/events): {' '.join(trace)}")
        if logs != trace:
            failures.append(f"/log {logs} differs from /taskgram/events {trace}")
        print(f"attachments: {', '.join(a.name for a in reader.iter_attachments())}")
        print(f"metadata: {', '.join(m.name for m in reader.iter_metadata())}")

    for failure in failures:
        print(f"FAIL: {failure}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
