"""Pretty-prints nvdb_expected's JSON (stdin to stdout) with one probe per line."""

import json
import sys


def enc(o, ind=0):
    pad = " " * ind
    nested = isinstance(o, dict) and any(
        isinstance(v, dict) or (isinstance(v, list) and v and isinstance(v[0], dict))
        for v in o.values()
    )
    if nested:
        items = [f"{pad} {json.dumps(k)}: {enc(v, ind + 1)}" for k, v in o.items()]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(o, list) and o and isinstance(o[0], dict):
        return "[\n" + ",\n".join(f"{pad} " + enc(v, ind + 1) for v in o) + f"\n{pad}]"
    return json.dumps(o)


print(enc(json.load(sys.stdin)))
