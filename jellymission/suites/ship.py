"""`jellymission ship DIR [DIR ...] NAME=POLICY.pt [NAME=POLICY.pt ...]`: a controller file into the package
(controllers/shipped/NAME.pt, its curves and its card NAME.json) with the evaluations it was chosen on.

Each DIR is a folder that `jellymission evaluate` wrote. The card's `evaluations` is one entry per DIR
holding the controller, in the order given: the suite, split and baseline of the folder's summary, the
folder, and the controller's summary for every family it ran there, exactly as summary.json has it (a
test holds every shipped card to its folders). POLICY.pt was evaluated under its file stem or under NAME
(a shipped controller re-carded: POLICY.pt is the shipped file, and only its card is written).

The card is the one beside POLICY.pt (POLICY.json), or the one a period-map file carries inside it with
its search settings. A card that does not carry its recipe names missions/recipes/NAME.yaml, which must
exist. Nothing is written until every folder and file has been read and checked.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigError
from ..files import read_torch, write_text

RECIPES = Path("missions") / "recipes"  # relative to the current folder: a clone's root


def evaluation_entry(folder: Path, name: str, evaluated_as: str | None = None) -> dict | None:
    """The card's entry for one evaluation folder: what its summary.json says of `evaluated_as` (default
    `name`), or None where the folder holds no run of it."""
    path = Path(folder) / "summary.json"
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ConfigError(f"{path}: not an evaluation's summary ({e})") from None
    if "families" not in summary:
        raise ConfigError(f"{path}: not a suite evaluation's summary (no families)")
    evaluated_as = evaluated_as or name
    families = {family: entry["controllers"][evaluated_as] for family, entry in summary["families"].items()
                if evaluated_as in entry["controllers"]}
    if not families:
        return None
    entry = {"suite": summary["suite"], "split": summary["split"], "baseline": summary["baseline"],
             "folder": _shown(Path(folder)), "families": families}
    if evaluated_as != name:
        entry["evaluated_as"] = evaluated_as
    return entry


def _shown(folder: Path) -> str:
    """A folder as the card names it: relative to the current folder (a clone's root) where it lies inside."""
    try:
        return folder.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(folder.resolve())


def read_card(policy: Path) -> dict:
    """The card of a controller file: POLICY.json beside it, or the one a period-map file carries."""
    beside = policy.with_suffix(".json")
    if beside.is_file():
        return json.loads(beside.read_text())
    payload = read_torch(policy)
    if isinstance(payload, dict) and "card" in payload:
        return {**json.loads(payload["card"]), "search": payload.get("search")}
    raise ConfigError(f"{policy}: no card beside it ({beside.name}) and none inside it")


@dataclass
class Shipment:
    name: str
    source: Path
    card: dict


def prepare(folders: list[Path], policies: dict[str, Path], note: str | None = None,
            recipes: Path = RECIPES) -> list[Shipment]:
    """Every card as it will be written, checked before anything is."""
    shipments = []
    for name, source in policies.items():
        if not source.is_file():
            raise ConfigError(f"{name}={source}: no such file")
        card = read_card(source)
        entries = []
        for folder in folders:
            entry = evaluation_entry(folder, name)
            if entry is None and source.stem != name:
                entry = evaluation_entry(folder, name, source.stem)
            if entry is not None:
                entries.append(entry)
        if not entries:
            raise ConfigError(f"{name}: none of {', '.join(map(str, folders))} holds runs of {name} or {source.stem}")
        card.pop("evaluation", None)  # the earlier card shape, one evaluation as a dict
        card["evaluations"] = entries
        if not isinstance(card.get("recipe"), dict):  # a route card carries its recipe whole
            recipe = recipes / f"{name}.yaml"
            if not recipe.is_file():
                raise ConfigError(f"{name}: no recipe {recipe}; write the recipe the file was made with first")
            card["recipe"] = recipe.as_posix()
        if note:
            card["note"] = note
        shipments.append(Shipment(name, source, card))
    return shipments


def ship(folders: list[Path], policies: dict[str, Path], into: Path, note: str | None = None,
         recipes: Path = RECIPES) -> list[Shipment]:
    """Copy each controller file (and its curves) into `into` as NAME.pt and write its card NAME.json."""
    shipments = prepare(folders, policies, note, recipes)
    into.mkdir(parents=True, exist_ok=True)
    for s in shipments:
        target = into / f"{s.name}.pt"
        if s.source.resolve() != target.resolve():  # a shipped controller re-carded: its card only
            shutil.copyfile(s.source, target)
            for suffix in (".curves.csv", ".curves.png"):
                if s.source.with_suffix(suffix).exists():
                    shutil.copyfile(s.source.with_suffix(suffix), into / f"{s.name}{suffix}")
        write_text(into / f"{s.name}.json", json.dumps(s.card, indent=1) + "\n")
    return shipments
