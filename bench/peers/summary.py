"""The peer table: each peer row beside the volscope row it is compared
with, and the ratio peer time / volscope time (above 1: volscope is
faster). Reads OUT/perf.json and OUT/peers.jsonl from run.sh."""

import json
import pathlib
import sys

out = pathlib.Path(sys.argv[1])
meta = json.loads((out / "perf.json").read_text())
print(f"Adapter (volscope): {meta['adapter']}. Image {meta['size']}².\n")
print("| peer | volume | samples/ray like | peer ms | volscope ms | ratio | peer rmse | volscope rmse |")
print("|---|---|---|---|---|---|---|---|")
for line in (out / "peers.jsonl").read_text().splitlines():
    if not line.strip().startswith("{"):
        continue
    r = json.loads(line)
    like = f"N={r.get('slices_equiv', r.get('volscope_slices'))}"
    rm = r.get("rmse")
    print(
        f"| {r['peer']} | {r['dims']}³ | {like} | {r['ms']:.2f} | {r.get('volscope_ms', float('nan')):.2f} | "
        f"{r.get('ratio', float('nan')):.2f} | {'n/a' if rm is None else f'{rm:.2e}'} | "
        f"{r.get('volscope_rmse', float('nan')):.2e} |"
    )
