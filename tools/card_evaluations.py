"""Put a shipped policy's navigation-suite evaluations on its card, from the evaluation folders' summaries.

    python tools/card_evaluations.py NAME DIR [DIR ...]

NAME is the shipped policy (jellymission/controllers/shipped/NAME.json); each DIR is a folder that
`jellymission evaluate --suite ...` wrote, with NAME among its controllers. The card's `evaluation`
becomes one entry per folder, in the order given: the suite, split, baseline and folder, and NAME's
summary for every family it ran there (reached, times, paired differences, contacts). Run it again
when a folder's evaluation grows; the card then says what the folder says.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "jellymission" / "controllers" / "shipped"


def suite_evaluation(folder: Path, name: str) -> dict:
    summary = json.loads((folder / "summary.json").read_text())
    families = {family: entry["controllers"][name] for family, entry in summary["families"].items()
                if name in entry["controllers"]}
    if not families:
        raise SystemExit(f"{folder / 'summary.json'}: no runs of {name}")
    return {"suite": summary["suite"], "split": summary["split"], "baseline": summary["baseline"],
            "folder": str(folder.resolve().relative_to(ROOT)), "families": families}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("name")
    p.add_argument("folders", nargs="+", type=Path)
    a = p.parse_args()
    path = SHIPPED / f"{a.name}.json"
    if not path.exists():
        raise SystemExit(f"{path}: no such shipped card")
    card = json.loads(path.read_text())
    card["evaluation"] = [suite_evaluation(folder, a.name) for folder in a.folders]
    path.write_text(json.dumps(card, indent=1) + "\n")
    for e in card["evaluation"]:
        got = ", ".join(f"{f} {c['successes']}/{c['runs']}" for f, c in e["families"].items())
        print(f"{a.name}, {e['split']} ({e['folder']}): {got}")


if __name__ == "__main__":
    main()
