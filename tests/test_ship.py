"""Shipped controllers and their cards: every card's `evaluations` is a list of suite summaries that says
what its folders say, every shipped name loads, and `jellymission ship` writes such a card (and nothing
at all when an input is wrong)."""

from __future__ import annotations

import json
import shutil

import pytest
from mission_helpers import ROOT

from jellymission.cli import main
from jellymission.controllers import SHIPPED, SHIPPED_DIR, load

CARDS = sorted(p for p in SHIPPED_DIR.glob("*.json"))


def test_every_shipped_controller_has_a_card_and_loads():
    assert {p.stem for p in CARDS} == {f.removesuffix(".pt") for f in SHIPPED.values()}
    for name in SHIPPED:
        assert load(name).name == name


@pytest.mark.parametrize("card", CARDS, ids=[p.stem for p in CARDS])
def test_a_shipped_card_carries_its_evaluation_folders_summaries(card):
    """A folder grown or rerun without its cards following fails here (`jellymission ship` remakes them)."""
    data = json.loads(card.read_text())
    assert "evaluation" not in data and isinstance(data["evaluations"], list) and data["evaluations"]
    for e in data["evaluations"]:
        summary = json.loads((ROOT / e["folder"] / "summary.json").read_text())
        assert (summary["suite"], summary["split"], summary["baseline"]) == (e["suite"], e["split"], e["baseline"])
        name = e.get("evaluated_as", card.stem)
        assert e["families"] == {f: v["controllers"][name] for f, v in summary["families"].items()
                                 if name in v["controllers"]}


def test_ship_writes_the_card_from_the_folders(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)  # folders and recipes as the cards name them, relative to a clone's root
    folders = [e["folder"] for e in json.loads((SHIPPED_DIR / "mpc.json").read_text())["evaluations"]]
    source = tmp_path / "src" / "mpc-new.pt"
    source.parent.mkdir()
    shutil.copyfile(SHIPPED_DIR / "mpc.pt", source)
    shutil.copyfile(SHIPPED_DIR / "mpc.json", source.with_suffix(".json"))
    card = json.loads(source.with_suffix(".json").read_text())
    card["evaluation"] = {"runs": 20}  # the earlier card shape goes
    source.with_suffix(".json").write_text(json.dumps(card))
    into = tmp_path / "shipped"
    assert main(["ship", *folders, f"mpc={source}", "--into", str(into)]) == 0
    assert "mpc: test (docs/suite-runs/" in capsys.readouterr().out
    assert sorted(p.name for p in into.iterdir()) == ["mpc.json", "mpc.pt"]
    assert json.loads((into / "mpc.json").read_text()) == json.loads((SHIPPED_DIR / "mpc.json").read_text())
    assert (into / "mpc.pt").read_bytes() == source.read_bytes()


@pytest.mark.parametrize("items, line", [
    (["docs/suite-runs/no-such-folder", "mpc=SRC"], "summary.json"),
    (["docs/suite-runs/dask-along", "mpc=SRC"], "mpc: none of"),  # heading's runs only
    (["docs/suite-runs/test-2", "nameless=SRC"], "nameless: no recipe"),
    (["docs/suite-runs/test-2"], "ship: give"),
])
def test_ship_refuses_in_one_line_and_writes_nothing(tmp_path, monkeypatch, capsys, items, line):
    monkeypatch.chdir(ROOT)
    source = tmp_path / "mpc.pt"
    shutil.copyfile(SHIPPED_DIR / "mpc.pt", source)
    shutil.copyfile(SHIPPED_DIR / "mpc.json", source.with_suffix(".json"))
    card = json.loads(source.with_suffix(".json").read_text())
    card.pop("recipe")
    source.with_suffix(".json").write_text(json.dumps(card))
    into = tmp_path / "shipped"
    assert main(["ship", *[i.replace("SRC", str(source)) for i in items], "--into", str(into)]) == 2
    (err,) = capsys.readouterr().err.strip().splitlines()
    assert line in err and not into.exists()
