"""Compare two results.json files step by step (see compare-behaviour.sh)."""
import json
import sys

name, old_path, new_path, rel = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
old, new = (json.load(open(p)) for p in (old_path, new_path))
tol = old.get("scene", {}).get("solver", {}).get("tolerance", 1e-10)
bad = []
if old["status"] != new["status"]:
    bad.append(f"status {old['status']} -> {new['status']}")
if len(old["steps"]) != len(new["steps"]):
    bad.append(f"steps {len(old['steps'])} -> {len(new['steps'])}")
worst = 0.0
for k, (a, b) in enumerate(zip(old["steps"], new["steps"])):
    for key in ("negative_eigenvalues", "zero_eigenvalues"):
        if a.get(key) != b.get(key):
            bad.append(f"step {k}: {key} {a.get(key)} -> {b.get(key)}")
    for key in ("lambda", "force", "energy"):
        x, y = a.get(key), b.get(key)
        if x is None and y is None:
            continue
        if x is None or y is None:
            bad.append(f"step {k}: {key} {x} -> {y}")
            continue
        d = abs(x - y) / max(abs(x), abs(y), 1e-300)
        worst = max(worst, d if x != y else 0.0)
        if d > rel:
            bad.append(f"step {k}: {key} {x!r} -> {y!r} (relative {d:.2e})")
    for r in (a, b):
        floor = max(tol, r.get("residual_floor") or 0.0)
        if r["residual"] > floor * (1 + 1e-9):
            bad.append(f"step {k}: residual {r['residual']:.2e} above {floor:.2e}")
        if r["constraint_violation"] > 1e-9:
            bad.append(f"step {k}: constraint violation {r['constraint_violation']:.2e}")
it = lambda r: sum(s.get("iterations", 0) for s in r["steps"])
fa = lambda r: r.get("statistics", {}).get("numeric_factorizations")
print(f"{name:40s} {'ok ' if not bad else 'BAD'} steps {len(new['steps']):4d}  "
      f"worst relative {worst:.1e}  iterations {it(old)} -> {it(new)}  "
      f"factorizations {fa(old)} -> {fa(new)}")
for line in bad[:10]:
    print("    " + line)
sys.exit(1 if bad else 0)
