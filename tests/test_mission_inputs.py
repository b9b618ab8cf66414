"""Bad mission files are refused at the door: one line `error: field.path: message` naming the field (or
the file), exit code 2, and no output folder; a close name is offered where one exists. Random documents
never end in a traceback."""

from __future__ import annotations

import json

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mission_helpers import cli, tiny, write

from jellymission.cli import main

BOMB = """\
a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x"]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]
d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]
e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]
f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]
g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]
name: bomb
kind: navigate
"""

BROKEN_CAVE = '{"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": '  # cut short
BOWTIE = json.dumps({"type": "Polygon", "coordinates": [[[0.2, 0.2], [0.6, 0.6], [0.6, 0.2], [0.2, 0.6], [0.2, 0.2]]]})

# (case, mission or raw text, the start of the one error line); "FILE" stands for the mission file's path
CASES = [
    ("seed is a string", tiny(seed="three"), "seed:"),
    ("box is a string", tiny(solver__box="big"), "solver.box:"),
    ("start has one number", tiny(swimmer__start=[0.4]), "swimmer.start:"),
    ("heading is a list", tiny(swimmer__heading=[90]), "swimmer.heading:"),
    ("record is a string", tiny(output__record="yes"), "output.record:"),
    ("unknown top-level key", {**tiny(), "speed": 3}, "speed:"),
    ("unknown solver key", tiny(solver__grid=64), "solver.grid:"),
    ("negative radius", tiny(world={"obstacles": [{"circle": {"centre": [0.4, 0.45], "radius": -0.06}}]}),
     "world.obstacles.0.circle.radius:"),
    ("negative box", tiny(solver__box=-0.8), "solver.box:"),
    ("negative periods", tiny(limits={"periods": -5}), "limits.periods:"),
    ("zero sensing range", tiny(sensing={"radius": 0}), "sensing.radius:"),
    ("NaN Reynolds number", tiny(solver__reynolds=float("nan")), "solver.reynolds:"),
    ("resolution 12", tiny(solver__resolution=12), "solver.resolution:"),
    ("unknown stepping", tiny(solver__stepping="turbo"), "solver.stepping:"),
    ("box not FFT-friendly", tiny(solver__box=1.1), "solver.box:"),
    ("box smaller than the domain", tiny(world={"domain": [0, 0, 1.6, 1.6]}), "solver.box:"),
    ("missing kind", tiny(kind=None), "kind:"),
    ("unknown kind", tiny(kind="fly"), "kind:"),
    ("bad name", tiny(name="../escape"), "name:"),
    ("navigate without target", tiny(target=None), "target:"),
    ("explore with a target", tiny(kind="explore"), "target:"),
    ("explore without a cave", tiny(kind="explore", target=None), "world.cave:"),
    ("obstacle of two kinds", tiny(world={"obstacles": [{"circle": {"centre": [0.4, 0.45], "radius": 0.06},
                                                          "box": [0.1, 0.1, 0.2, 0.2]}]}), "world.obstacles.0:"),
    ("polygon of two points", tiny(world={"obstacles": [{"polygon": [[0.1, 0.1], [0.2, 0.2]]}]}),
     "world.obstacles.0.polygon:"),
    ("wall of zero length", tiny(world={"walls": [[[0.1, 0.7], [0.1, 0.7]]]}), "world.walls.0:"),
    ("missing cave file", tiny(world={"cave": "no_such_cave.geojson"}), "world.cave:"),
    ("broken cave file", tiny(world={"cave": "broken.geojson"}), "world.cave:"),
    ("self-intersecting cave", tiny(world={"cave": "bowtie.geojson"}), "world.cave:"),
    ("unknown policy", tiny(policy="no_such_policy"), "policy:"),
    ("start inside an obstacle", tiny(swimmer__start=[0.4, 0.45]), "swimmer.start:"),
    ("start outside the domain", tiny(swimmer__start=[0.9, 0.25]), "swimmer.start:"),
    ("bell too close to a wall", tiny(world={"walls": [[[0.46, 0.0], [0.46, 0.8]]]}, target=[0.3, 0.62]),
     "swimmer.start:"),
    ("target outside the domain", tiny(target=[1.2, 0.62]), "target:"),
    ("target inside an obstacle", tiny(target=[0.4, 0.45]), "target:"),
    ("empty file", "", "FILE"),
    ("only comments", "# nothing here\n", "FILE"),
    ("not YAML", "name: [unclosed\nkind: navigate: navigate\n", "FILE"),
    ("YAML alias bomb", BOMB, "FILE"),
    ("recursive alias", "&a [*a]\n", "FILE"),
    ("binary file", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00", "FILE"),
    ("not UTF-8", b"name: \xff\xfe\n", "FILE"),
    ("top level is a list", "- name: q\n- kind: navigate\n", "FILE"),
]


def _write_case(tmp_path, content):
    (tmp_path / "broken.geojson").write_text(BROKEN_CAVE)
    (tmp_path / "bowtie.geojson").write_text(BOWTIE)
    path = tmp_path / "mission.yaml"
    if isinstance(content, dict):
        write(path, content)
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return path


def test_there_are_at_least_25_malformed_missions():
    assert len(CASES) >= 25


@pytest.mark.parametrize("case, content, field", CASES, ids=[c[0] for c in CASES])
def test_malformed_mission_one_line_exit_2_no_output(case, content, field, tmp_path, capsys):
    path = _write_case(tmp_path, content)
    out = tmp_path / "out"
    for argv in (["validate", str(path)], ["run", str(path), "--out", str(out), "--no-progress"]):
        code = main(argv)
        captured = capsys.readouterr()
        lines = captured.err.strip().splitlines()
        assert code == 2, (case, captured.err)
        assert len(lines) == 1, (case, lines)
        expected = "error: " + (str(path) if field == "FILE" else field)
        assert lines[0].startswith(expected), (case, lines[0])
        assert len(lines[0]) > len(expected) + 5  # says what is wrong, not only where
        assert captured.out == ""
        assert not out.exists(), case


def test_console_refuses_an_alias_bomb_without_a_traceback(tmp_path):
    path = _write_case(tmp_path, BOMB)
    p = cli("run", path, "--out", tmp_path / "out", cwd=tmp_path, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines() == [p.stderr.strip()] and "expands" in p.stderr
    assert not (tmp_path / "out").exists()


def test_valid_mission_validates(tmp_path, capsys):
    path = _write_case(tmp_path, tiny())
    assert main(["validate", str(path)]) == 0
    assert "valid navigate mission 'tiny'" in capsys.readouterr().out


def test_schema_is_json_with_units(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert set(schema["properties"]) >= {"name", "kind", "seed", "dynamics", "solver", "swimmer", "world", "target",
                                         "sensing", "planner", "policy", "limits", "output"}
    # every leaf field says what it is, with its unit
    for name, model in schema["$defs"].items():
        for field, prop in model.get("properties", {}).items():
            assert prop.get("description"), f"{name}.{field} has no description"


KEYS = ["name", "kind", "seed", "dynamics", "solver", "swimmer", "world", "target", "sensing", "planner", "policy",
        "limits", "output", "box", "resolution", "reynolds", "stepping", "start", "heading", "sensor", "cave",
        "obstacles", "walls", "circle", "centre", "radius", "polygon", "random", "count", "periods", "record",
        "domain"]
scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                    st.text(max_size=12), st.sampled_from(["navigate", "explore", "fluid", "kinematic", "fast",
                                                           "heading", "caves/fork.geojson"]))
documents = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=5),
                            st.dictionaries(st.one_of(st.sampled_from(KEYS), st.text(max_size=8)), inner, max_size=6)),
    max_leaves=30,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(document=documents)
def test_random_documents_never_end_in_a_traceback(document, tmp_path_factory, capsys):
    folder = tmp_path_factory.mktemp("random")
    path = folder / "mission.yaml"
    path.write_text(yaml.safe_dump(document))
    code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert code in (0, 2)
    if code == 2:
        assert err.strip() and "Traceback" not in err


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(raw=st.one_of(st.binary(max_size=200), st.text(max_size=200)))
def test_random_bytes_never_end_in_a_traceback(raw, tmp_path_factory, capsys):
    path = tmp_path_factory.mktemp("raw") / "mission.yaml"
    path.write_bytes(raw if isinstance(raw, bytes) else raw.encode("utf-8", "surrogatepass"))
    code = main(["validate", str(path)])
    assert code in (0, 2)
    assert "Traceback" not in capsys.readouterr().err


def test_a_refused_mission_prints_only_our_line(tmp_path):
    """A NaN in a cave file and a policy file of another pickle protocol: one line from us, no library
    warning before it (shapely's RuntimeWarning, torch's UserWarning)."""
    import torch

    (tmp_path / "cave.geojson").write_text(
        '{"type": "Feature", "properties": {"role": "cave"}, "geometry": {"type": "Polygon", '
        '"coordinates": [[[0, 0], [1, 0], [1, NaN], [0, 1], [0, 0]]]}}')
    torch.save({"format": "something else"}, tmp_path / "old.pt", _use_new_zipfile_serialization=False)
    cave = write(tmp_path / "cave.yaml", tiny(kind="explore", target=None, world={"cave": "cave.geojson"},
                                              swimmer={"start": [0.5, 0.5]}))
    policy = write(tmp_path / "policy.yaml", tiny(policy="old.pt"))
    for path, field in ((cave, "world.cave"), (policy, "policy")):
        p = cli("validate", path)
        assert p.returncode == 2
        (line,) = p.stderr.strip().splitlines()
        assert line.startswith(f"error: {field}:"), p.stderr


# (case, mission, the one error line, whole): a misspelt name is answered with the name meant
CLOSE_NAMES = [
    ("misspelt section", {**tiny(swimmer=None), "swimer": tiny()["swimmer"]}, "error: swimer: unknown key; did you mean 'swimmer'?"),
    ("misspelt key", tiny(limits={"period": 3}), "error: limits.period: unknown key; did you mean 'periods'?"),
    ("misspelt obstacle key", tiny(world={"obstacles": [{"circle": {"centre": [0.4, 0.45], "radius": 0.06, "radus": 1}}]}),
     "error: world.obstacles.0.circle.radus: unknown key; did you mean 'radius'?"),
    ("misspelt kind", tiny(kind="navigat"), "error: kind: must be one of navigate, explore, got 'navigat'; "
     "did you mean 'navigate'?"),
    ("misspelt sensor", tiny(swimmer__sensor="presure_skin"), "error: swimmer.sensor: must be one of lagrangian, "
     "pressure_skin, got 'presure_skin'; did you mean 'pressure_skin'?"),
    ("misspelt policy", tiny(policy="mcp"), "did you mean 'mpc'?"),
]


@pytest.mark.parametrize("case, content, expected", CLOSE_NAMES, ids=[c[0] for c in CLOSE_NAMES])
def test_a_close_name_is_offered(case, content, expected, tmp_path, capsys):
    path = _write_case(tmp_path, content)
    assert main(["validate", str(path)]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line == expected if expected.startswith("error:") else expected in line, line


def test_an_unknown_key_far_from_any_lists_the_keys_there(tmp_path, capsys):
    path = _write_case(tmp_path, tiny(solver__xyzzy=1))
    assert main(["validate", str(path)]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("error: solver.xyzzy: unknown key (the keys here: box, ") and "did you mean" not in line


def test_file_errors_say_what_a_relative_path_is_relative_to(tmp_path, capsys):
    (tmp_path / "caves").mkdir()
    (tmp_path / "caves" / "old.pt").write_text("not a policy\n")
    for content, words in [(tiny(world={"cave": "missions/caves/fork.geojson"}),
                            f"is relative to the mission file's folder, {tmp_path}"),
                           (tiny(policy="policies/p.pt"), f"is relative to the mission file's folder, {tmp_path}"),
                           (tiny(policy="caves/old.pt"), "not a policy file, a text file (it begins 'not a policy')")]:
        assert main(["validate", str(_write_case(tmp_path, content))]) == 2
        (line,) = capsys.readouterr().err.strip().splitlines()
        assert words in line, line


def test_suite_show_names_its_own_flag_and_the_family_meant(capsys):
    from mission_helpers import ROOT

    assert main(["suite", "show", str(ROOT / "missions" / "suites" / "navigation.yaml"), "--family", "pasage"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("error: --family: no family 'pasage' in the suite; did you mean 'passage'?"), line
