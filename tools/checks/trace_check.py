"""Opens an idcfd trace with the MCAP project's Python reader and validates every JSON message
against the JSON schema embedded for its channel (the Foxglove well-known schemas and idcfd's).

    python3 -m venv .venv && .venv/bin/pip install mcap jsonschema
    .venv/bin/python tools/checks/trace_check.py t.mcap
"""
import collections
import json
import sys

import jsonschema
from mcap.reader import make_reader

path = sys.argv[1]
counts = collections.Counter()
errors = collections.Counter()
validators = {}
with open(path, "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    for schema, channel, message in reader.iter_messages():
        counts[channel.message_encoding] += 1
        if schema is None or schema.encoding != "jsonschema":
            continue
        if schema.id not in validators:
            validators[schema.id] = jsonschema.Draft7Validator(json.loads(schema.data))
        for _ in validators[schema.id].iter_errors(json.loads(message.data)):
            errors[schema.name] += 1
    attachments = [a.name for a in reader.iter_attachments()]
    metadata = {m.name: m.metadata for m in reader.iter_metadata()}
print(f"{path}: {summary.statistics.message_count} messages, {len(summary.chunk_indexes)} chunks, "
      f"attachments {attachments}, metadata {sorted(metadata)}")
print("messages by encoding:", dict(counts))
print("schemas:", sorted({s.name for s in summary.schemas.values()}))
print("schema violations:", dict(errors) or "none")
sys.exit(1 if errors else 0)
