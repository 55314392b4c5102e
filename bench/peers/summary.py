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

# At equal or lower error: for each peer row with an error, the fastest
# volscope row of the same volume (any path, classification, slice count or
# termination in perf.json) whose error is no larger.
rows = meta["rows"]
lines = []
for line in (out / "peers.jsonl").read_text().splitlines():
    if not line.strip().startswith("{"):
        continue
    r = json.loads(line)
    if r.get("rmse") is None:
        continue
    fits = [v for v in rows if v["dims"] == r["dims"] and v.get("rmse") is not None and v["rmse"] <= r["rmse"]]
    if not fits:
        continue
    best = min(fits, key=lambda v: v["ms"])
    what = f"{best['path']} {best['classify']} N={best['slices']} term {best['termination']:g}"
    lines.append(
        f"| {r['peer']} | {r['dims']}³ | N={r.get('slices_equiv')} | {r['ms']:.2f} | {r['rmse']:.2e} | "
        f"{what} | {best['ms']:.2f} | {best['rmse']:.2e} | {r['ms'] / best['ms']:.2f} |"
    )
if lines:
    print("\nAt equal or lower error (the fastest volscope row whose rmse is no larger than the peer's):\n")
    print("| peer | volume | peer samples/ray like | peer ms | peer rmse | volscope row | volscope ms | volscope rmse | ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(lines))
