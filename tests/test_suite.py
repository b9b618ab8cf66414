"""Suites (missions/suites/*.yaml): the file validates, every family makes valid, deterministic missions
for each split with disjoint seeds, single_obstacle keeps its layouts, a tiny suite evaluates end to end
through the command line and resumes, the evaluator's settings pick seeds, limits and contact ends; and
the episode's left_box end."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from mission_helpers import ROOT, cli, tiny

from jellymission.episode import Watch
from jellymission.mission import Mission
from jellymission.mission.mission import MissionError
from jellymission.scales import D0
from jellymission.suites.evaluate import evaluate
from jellymission.suites.schema import SPLITS, Suite, load_suite
from jellymission.suites.settings import Evaluation
from jellymission.swimmer.swimmer import FlowParameters

NAVIGATION = ROOT / "missions" / "suites" / "navigation.yaml"
TINY = ROOT / "tests" / "data" / "suites" / "tiny.yaml"
FAMILIES = ["single_obstacle", "obstacle_field", "external_flow", "passage", "along_wall", "open_water", "cave_navigate",
            "explore"]


@pytest.fixture(scope="module")
def suite() -> Suite:
    return load_suite(NAVIGATION)


def test_the_navigation_suite_has_every_family_with_enough_test_instances(suite):
    assert set(FAMILIES) <= set(suite.families)
    for family in FAMILIES:
        least = 20 if family == "single_obstacle" else 5 if family == "explore" else 10
        assert len(suite.seeds(family, "test")) >= least, family
    assert {suite.instance("explore", "test", i)["world"].get("cave", "").rsplit("/", 1)[-1] for i in range(2)} \
        == {"fork.geojson", "loop.geojson"}


@pytest.mark.parametrize("family", FAMILIES)
def test_each_family_makes_valid_deterministic_missions_with_disjoint_splits(suite, family):
    seen = {}
    for split in SPLITS:
        seeds = suite.seeds(family, split)
        for index, seed in enumerate(seeds):
            document = suite.instance(family, split, index)
            assert document == suite.instance(family, split, index)  # the seed alone decides
            assert document["seed"] == seed and document["name"] == f"{family}-{seed}"
            mission = Mission.from_dict(yaml.safe_load(yaml.safe_dump(document)), base_dir=suite.base_dir)
            mission.validate()  # the world, the start, the box, the controller, as `run` checks them
            assert mission.spec.kind == ("explore" if family == "explore" else "navigate")
            seen[(split, seed)] = json.dumps(document, sort_keys=True)
        for other in SPLITS:
            if other != split:
                assert set(seeds).isdisjoint(suite.seeds(family, other))
    # instances differ from seed to seed (not one mission repeated)
    assert len(set(seen.values())) == len(seen)


def test_generated_worlds_follow_the_issue(suite):
    """Spot checks of what each family promises."""
    from jellymission.scales import D0

    for i in range(10):
        m = Mission.from_dict(suite.instance("obstacle_field", "test", i), base_dir=suite.base_dir)
        assert 5 <= len(m.scene.world.obstacles) <= 8 and m.scene.flow.box == 1.6
        o = Mission.from_dict(suite.instance("open_water", "test", i), base_dir=suite.base_dir).scene
        assert o.flow.box == 3.2 and 4 * D0 - 1e-9 <= np.hypot(*(o.target - o.start)) <= 8 * D0 + 1e-9
        w = Mission.from_dict(suite.instance("along_wall", "test", i), base_dir=suite.base_dir).scene
        from shapely.geometry import LineString

        line = LineString([w.start, w.target])
        wall = w.world.walls[0]
        assert 0.75 * D0 - 1e-6 <= wall.distance(line) and line.hausdorff_distance(wall) > 0
        assert max(wall.distance(LineString([w.start, w.start])), wall.distance(LineString([w.target] * 2))) \
            <= 1.5 * D0 + 1e-6
    # external flow: the paper's figure 11, a field as the mission's (4-8 blobs) across a diagonal crossing of
    # some 15 d0, every corner used
    corners = set()
    for i in range(10):
        e = Mission.from_dict(suite.instance("external_flow", "test", i), base_dir=suite.base_dir).scene
        assert 4 <= len(e.world.obstacles) <= 8 and e.flow.box == 1.6
        assert 13 * D0 <= np.hypot(*(e.target - e.start)) <= 17 * D0
        corners.add((bool(e.start[0] > 0.8), bool(e.start[1] > 0.8)))
    assert len(corners) == 4
    # open water: the bearings from the start heading cover the circle, behind included
    bearings = []
    for i in range(10):
        o = Mission.from_dict(suite.instance("open_water", "test", i), base_dir=suite.base_dir).scene
        bearings.append((np.degrees(np.arctan2(*(o.target - o.start)[::-1]) - o.heading) + 180) % 360 - 180)
    assert min(bearings) < -150 + 30 and max(bearings) > 90


def test_single_obstacle_instances_keep_their_layouts(suite):
    """The paper's figure 8 jittered, seed for seed the layouts of every single-obstacle result so far."""
    for split in SPLITS:
        for index, seed in enumerate(suite.seeds("single_obstacle", split)):
            document = suite.instance("single_obstacle", split, index)
            start, heading, target = document["swimmer"]["start"], document["swimmer"]["heading"], document["target"]
            circle = document["world"]["obstacles"][0]["circle"]
            assert abs(start[0] - 0.8) <= 0.1 and start[1] == 0.25 and abs(heading - 90) <= 10
            assert abs(circle["centre"][0] - 0.8) <= 0.1 and abs(circle["centre"][1] - 0.72) <= 0.05
            assert D0 <= circle["radius"] <= 1.5 * D0 and abs(target[0] - 0.8) <= 0.15 and target[1] == 1.25
            assert document["solver"]["box"] == 1.6 and document["limits"]["periods"] == 50
    assert list(suite.seeds("single_obstacle", "test")) == list(range(1000, 1020))
    # the pinned evaluation's layout (tests/test_pins.py), as the first evaluator drew it
    document = suite.mission("single_obstacle", 1004)
    assert document["swimmer"]["start"] == [0.700176090548143, 0.25]
    assert document["swimmer"]["heading"] == 82.60302624255263
    assert document["world"]["obstacles"] == [{"circle": {"centre": [0.7276954730597183, 0.7080654636947237],
                                                          "radius": 0.13103369024289938}}]
    assert document["target"] == [0.9011278303747956, 1.25]


def test_the_evaluation_settings_pick_families_seeds_limits_and_resolution(suite):
    plain = Evaluation()
    assert plain.suite_path().as_posix() == "missions/suites/navigation.yaml" and plain.split == "test"
    assert plain.chosen(suite) == ["single_obstacle"]  # the first form: the paper's figure 8
    assert Evaluation(suite=NAVIGATION).chosen(suite) == suite.families
    assert Evaluation(families=["passage"]).chosen(suite) == ["passage"]
    assert plain.seeds(suite, "single_obstacle") == range(1000, 1020)
    assert Evaluation(count=3).seeds(suite, "single_obstacle") == range(1000, 1003)
    assert Evaluation(first_seed=1004, count=1).seeds(suite, "single_obstacle") == range(1004, 1005)
    assert Evaluation(split="held_out").seeds(suite, "passage") == suite.seeds("passage", "held_out")
    as_kept = plain.mission(suite, "single_obstacle", 1004)
    assert as_kept == json.loads(json.dumps(suite.mission("single_obstacle", 1004, relative=True)))
    changed = Evaluation(periods=8, resolution=8).mission(suite, "single_obstacle", 1004)
    assert changed["limits"]["periods"] == 8.0 and changed["solver"]["resolution"] == 8
    assert {k: v for k, v in changed.items() if k not in ("limits", "solver")} == \
        {k: v for k, v in as_kept.items() if k not in ("limits", "solver")}
    with pytest.raises(MissionError, match="--families: no family 'maze'"):
        Evaluation(families=["maze"]).seeds(suite, "maze")


def test_contact_ends_a_run_where_the_mission_says_so(tmp_path):
    """limits.contact_ends (a family's template sets it for all its instances): the run's watch ends the
    episode at contact (the bell within 2 cells of a boundary) and near the box's edge; without it the
    watch only measures, and the bell swims on through contact."""
    from jellymission.mission.run import MissionRun, make_body

    for contact_ends in (False, True):
        mission = Mission.from_dict(tiny(limits={"periods": 1, "contact_ends": contact_ends}, output={"record": False}))
        scene = mission.scene
        watch = MissionRun(scene, mission.controller, None, mission.resolved(), False)._episode(make_body(scene)).watch
        assert watch.ends is contact_ends
        near = scene.markers[:1] + scene.origin + [0.0, 1.5 * 0.1 / 8]  # 1.5 cells from a boundary marker
        assert watch.end(near, watch.gap(near)) == ("contact" if contact_ends else None)
    document = {"name": "c", "splits": {"tuning": {"first": 10000, "count": 1}, "held_out": {"first": 2000, "count": 1},
                                        "test": {"first": 1000, "count": 1}},
                "families": {"so": {"generator": "single_obstacle", "template": {"limits": {"contact_ends": True}}}}}
    suite = Suite.from_dict(document)
    assert Evaluation(suite=tmp_path).mission(suite, "so", 1000)["limits"]["contact_ends"] is True


@pytest.mark.parametrize("change, field", [
    ({"familes": {}}, "familes: unknown key"),
    ({"families": {"a": {"generator": "single_obstacle", "jiter": {}}}}, "families.a.jiter: unknown key"),
    ({"families": {"a": {"generator": "maze"}}}, "families.a.generator:"),
    ({"families": {"a": {"generator": "passage", "jitter": {"gap": [1, 2]}}}}, "families.a.jitter.gap: unknown key"),
    ({"families": {"a": {"generator": "passage", "template": {"solver": {"bx": 1}}}}},
     "families.a.template.solver.bx: unknown key"),
    ({"families": {"a": {"generator": "passage", "splits": {"test": {"first": 10000, "count": 5}}}}},
     "families.a.splits: test seeds 10000-10004 leave 1000-1999"),
    ({"families": {"a": {"generator": "explore", "scale": 0.5}}}, "families.a.scale:"),
])
def test_a_bad_suite_is_one_line_naming_the_field(tmp_path, change, field):
    document = {"name": "bad", "splits": {"tuning": {"first": 10000, "count": 1}, "held_out": {"first": 2000, "count": 1},
                                          "test": {"first": 1000, "count": 1}},
                "families": {"a": {"generator": "single_obstacle"}}, **change}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(MissionError) as e:
        load_suite(path)
    assert len(e.value.lines) == 1 and e.value.lines[0].startswith(field), e.value.lines
    if change.get("familes") is None and "jiter" not in str(change):
        return  # the command line's answer is checked on two of them (a fresh interpreter costs seconds)
    result = cli("suite", "show", path)
    assert result.returncode == 2 and result.stderr.strip().startswith(f"error: {field}") and len(result.stderr.splitlines()) == 1
    result = cli("evaluate", "--suite", path, "heading", "--out", tmp_path / "out", "--no-progress")
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1 and not (tmp_path / "out").exists()


def test_suite_show_prints_a_mission_that_validates(tmp_path):
    result = cli("suite", "show", NAVIGATION, "--family", "passage", "--split", "held-out", "--index", "2")
    assert result.returncode == 0, result.stderr
    path = tmp_path / "passage.yaml"
    path.write_text(result.stdout)
    assert cli("validate", path).returncode == 0


def test_a_tiny_suite_evaluates_through_the_cli_and_resumes(tmp_path):
    out = tmp_path / "eval"
    first = cli("evaluate", "--suite", TINY, "--split", "test", "heading", "--out", out, "--no-progress")
    assert first.returncode == 0, first.stderr
    for name in ("summary.md", "summary.json", "runs.csv", "trajectories_single_obstacle.png",
                 "trajectories_passage.png"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ran_now"] == 2 and set(summary["families"]) == {"single_obstacle", "passage"}
    entry = summary["families"]["single_obstacle"]["controllers"]["heading"]
    assert entry["runs"] == 1 and entry["time_capped_mean_T"] == 1.0
    runs = sorted((out / "runs").glob("*.json"))
    assert len(runs) == 2
    stamps = [p.stat().st_mtime_ns for p in runs]
    assert "| heading |" in (out / "summary.md").read_text()
    second = cli("evaluate", "--suite", TINY, "--split", "test", "heading", "--out", out, "--no-progress")
    assert second.returncode == 0, second.stderr
    assert json.loads((out / "summary.json").read_text())["ran_now"] == 0  # nothing run again
    assert [p.stat().st_mtime_ns for p in runs] == stamps


def test_a_stopped_evaluation_continues_a_run_from_its_checkpoint(tmp_path, monkeypatch):
    from jellymission.mission.run import MissionRun

    document = yaml.safe_load(TINY.read_text())
    document["defaults"]["output"]["checkpoint_every"] = 0.25  # every decision of the one period
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(document))
    settings = Evaluation(suite=path, families=["single_obstacle"])
    unbroken = evaluate(["heading"], tmp_path / "a", settings)
    assert unbroken["ran_now"] == 1 and not (tmp_path / "a" / "unfinished").exists()

    original, written = MissionRun._checkpoint, []

    def stop_after_two(self, episode):
        original(self, episode)
        written.append(self.saved_at)
        if len(set(written)) > 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(MissionRun, "_checkpoint", stop_after_two)
    with pytest.raises(KeyboardInterrupt):
        evaluate(["heading"], tmp_path / "b", settings)
    unfinished = tmp_path / "b" / "unfinished"
    assert [p.name for p in unfinished.iterdir()] == ["single_obstacle__1000__heading"]
    assert not list((tmp_path / "b" / "runs").glob("*.json"))
    monkeypatch.setattr(MissionRun, "_checkpoint", original)
    original_load, resumed = MissionRun._load, []

    def load(self):
        resumed.append(original_load(self))  # the decision it continues from
        return resumed[-1]

    monkeypatch.setattr(MissionRun, "_load", load)
    assert evaluate(["heading"], tmp_path / "b", settings)["ran_now"] == 1
    assert resumed == [max(written)] and resumed[0] > 0 and not unfinished.exists()
    a, b = (json.loads(next((tmp_path / d / "runs").glob("*.json")).read_text()) for d in ("a", "b"))
    assert a["track"] == b["track"] and a["t_over_T"] == b["t_over_T"] and a["status"] == b["status"]


def test_an_explore_record_stays_valid_when_the_suite_moves(tmp_path):
    """Records hold a cave file as the suite names it, so a clone elsewhere (or a worktree) keeps them."""
    import shutil

    document = {"name": "caves", "defaults": {"dynamics": "kinematic", "limits": {"periods": 2},
                                              "output": {"record": False, "map": False}},
                "splits": {"tuning": {"first": 10000, "count": 1}, "held_out": {"first": 2000, "count": 1},
                           "test": {"first": 1000, "count": 1}},
                "families": {"explore": {"generator": "explore", "jitter": {"caves": {1000: "fork.geojson"}}}}}
    here = tmp_path / "here"
    here.mkdir()
    (here / "caves.yaml").write_text(yaml.safe_dump(document))
    shutil.copy(ROOT / "missions" / "caves" / "fork.geojson", here / "fork.geojson")
    out = tmp_path / "eval"
    assert evaluate(["heading"], out, Evaluation(suite=here / "caves.yaml"))["ran_now"] == 1
    (record,) = (json.loads(p.read_text()) for p in (out / "runs").glob("*.json"))
    assert record["mission"]["world"]["cave"] == "fork.geojson"
    there = shutil.copytree(here, tmp_path / "there")
    shutil.rmtree(here)
    assert evaluate(["heading"], out, Evaluation(suite=there / "caves.yaml"))["ran_now"] == 0


def test_a_suite_on_a_dask_cluster_gives_the_runs_of_one_worker(tmp_path):
    from dask.distributed import LocalCluster

    here = evaluate(["heading"], tmp_path / "here", Evaluation(suite=TINY, workers=1))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        there = evaluate(["heading"], tmp_path / "there", Evaluation(suite=TINY, cluster=cluster.scheduler_address))
    assert there["ran_now"] == here["ran_now"] == 2
    for path in sorted((tmp_path / "here" / "runs").glob("*.json")):
        a, b = (json.loads(p.read_text()) for p in (path, tmp_path / "there" / "runs" / path.name))
        assert a["track"] == b["track"] and a["status"] == b["status"], path.name


def test_the_watch_ends_at_the_box_edge_whatever_ends_says():
    flow = FlowParameters(resolution=8, box=0.8)
    watch = Watch(np.zeros((0, 2)), flow, ends=False)
    inside = np.array([[0.4, 0.4], [0.45, 0.5]])
    assert watch.end(inside, watch.gap(inside)) is None
    assert watch.end(inside + [0, 0.8 - 0.5 - 0.01], np.inf) == "left_box"  # within 2 cells of the top
    assert watch.end(inside - [0.4 - 0.01, 0], np.inf) == "left_box"


def test_a_mission_heading_out_of_the_box_ends_left_box(tmp_path):
    # the bell's top 0.04 below the kernel width of the top edge, swimming up; the target far behind it
    mission = tiny(swimmer={"start": [0.4, 0.72], "heading": 90, "sensor": "pressure_skin"},
                   world={}, target=[0.15, 0.3], limits={"periods": 4}, output={"record": False})
    summary = Mission.from_dict(mission).run(tmp_path / "out")
    assert summary["status"] == "left_box", summary["status"]
    assert summary["t_over_T"] < 4
    assert summary["min_bell_wall_gap_d0"] is None  # open water: no boundary to measure against


def test_the_summary_pairs_against_heading_and_reports_exploration(tmp_path):
    """From run records alone (no fluid): capped means, paired differences, contacts, explore's times."""
    from jellymission.rundir import write_verified
    from jellymission.suites.evaluate import run_key, summarise

    (tmp_path / "runs").mkdir()

    def record(controller, seed, t, success, contact=0):
        r = {"controller": controller, "spec": controller, "family": "explore", "split": "test", "index": seed - 1000,
             "seed": seed, "kind": "explore", "status": "home" if success else "period_limit", "success": success,
             "t_over_T": t, "periods_limit": 100.0, "path_length_d0": 10.0 + seed - 1000,
             "min_bell_wall_gap_d0": 0.5, "contact_states": contact, "contact": contact > 0, "coverage": 1.0,
             "t90_T": t / 2, "explored_at_T": t * 0.8, "home_T": t if success else None, "message": None,
             "preview_home_T": 40.0 + 10 * (seed - 1000),
             "track": [[0.5, 0.5], [0.6, 0.5]], "seconds": 1.0, "wall_seconds": 1.0, "solver": None,
             "mission": {"name": f"explore-{seed}", "kind": "explore", "dynamics": "kinematic",
                         "swimmer": {"start": [0.5, 0.5]}, "world": {"domain": [0, 0, 1, 1]}}}
        write_verified(tmp_path / "runs" / f"{run_key('explore', seed, controller)}.json", json.dumps(r).encode())

    for seed, (a, b) in zip((1000, 1001, 1002), ((50, 40), (60, 45), (70, 90))):
        record("heading", seed, a, True)
        record("mpc", seed, b, seed != 1002, contact=2 if seed == 1001 else 0)
    summary = summarise(tmp_path)
    e = summary["families"]["explore"]["controllers"]["mpc"]
    assert e["successes"] == 2 and e["time_capped_mean_T"] == pytest.approx((40 + 45 + 100) / 3)
    assert e["paired"]["layouts"] == 2 and e["paired"]["mean_diff_T"] == pytest.approx(-12.5)
    assert e["paired_capped"]["layouts"] == 3 and e["paired_capped"]["mean_diff_T"] == pytest.approx((-10 - 15 + 30) / 3)
    assert e["contact_runs"] == 1 and e["contact_states"] == 2 and e["t90_median_T"] == pytest.approx(22.5)
    text = (tmp_path / "summary.md").read_text()
    assert "## explore" in text and "T_90" in text and "| mpc | 2/3 |" in text
    # the pace: home over the preview's (40, 50, 60 T), per instance, over the runs that came home
    assert e["pace"] == {1000: pytest.approx(1.0), 1001: pytest.approx(0.9)}
    assert e["pace_mean"] == pytest.approx(0.95) and e["pace_max"] == pytest.approx(1.0)
    assert "| 1001 | 50 | 60 (1.20) | 45 (0.90) |" in text and "| 1002 | 60 | 70 (1.17) | - |" in text
    assert (tmp_path / "trajectories_explore.png").is_file()


def test_repeats_count_each_instance_by_the_median_of_its_runs(tmp_path):
    """From run records alone: three repeats of two instances; times, successes and the paired difference
    are by instance (the median of its repeats, a failure at the limit), contacts and ends by run."""
    from jellymission.rundir import write_verified
    from jellymission.suites.evaluate import run_key, summarise

    (tmp_path / "runs").mkdir()

    def record(controller, seed, run, t, success, contact=0):
        team = {"bells": 2, "min_bell_spacing_d0": 0.4 - 0.1 * run, "bell_contact_states": 3 * (run == 2)}
        r = {**team, "controller": controller, "spec": controller, "family": "explore", "split": "tuning", "index": 0,
             "seed": seed, "run": run, "kind": "explore", "status": "home" if success else "period_limit",
             "success": success, "t_over_T": t, "periods_limit": 100.0, "path_length_d0": 10.0,
             "min_bell_wall_gap_d0": 0.5, "contact_states": contact, "contact": contact > 0, "coverage": 1.0,
             "t90_T": t / 2, "explored_at_T": t * 0.8 if success else None, "home_T": t if success else None,
             "preview_home_T": 40.0 + run, "message": None, "track": [[0.5, 0.5], [0.6, 0.5]], "seconds": 1.0,
             "wall_seconds": 1.0, "solver": None,
             "mission": {"name": f"explore-{seed}", "kind": "explore", "dynamics": "kinematic",
                         "swimmer": {"start": [0.5, 0.5]}, "world": {"domain": [0, 0, 1, 1]}}}
        key = run_key("explore", seed, controller, run)
        write_verified(tmp_path / "runs" / f"{key}.json", json.dumps(r).encode())

    for run, (a, b, c) in enumerate(((50, 40, 80), (60, 70, 90), (55, 45, 85))):
        record("heading", 1000, run, a, True)
        record("mpc", 1000, run, b, True, contact=1 if run == 1 else 0)
        record("heading", 1001, run, c, True)
    for run, (t, ok) in enumerate(((30, True), (100, False), (100, False))):
        record("mpc", 1001, run, t, ok)
    assert sorted(p.name for p in (tmp_path / "runs").glob("explore__1000__mpc*.json")) == \
        ["explore__1000__mpc.json", "explore__1000__mpc__run1.json", "explore__1000__mpc__run2.json"]
    summary = summarise(tmp_path)
    e = summary["families"]["explore"]["controllers"]["mpc"]
    # 1000: median of 40, 70, 45 is 45; 1001: home once in three, so not reached, at the limit
    assert (e["runs"], e["successes"], e["repeats"], e["repeat_runs"], e["repeat_successes"]) == (2, 1, 3, 6, 4)
    assert e["time_capped_mean_T"] == pytest.approx((45 + 100) / 2) and e["time_median_T"] == 45
    assert e["paired"]["layouts"] == 1 and e["paired"]["mean_diff_T"] == pytest.approx(45 - 55)
    assert e["paired_capped"]["mean_diff_T"] == pytest.approx((45 - 55 + 100 - 85) / 2)
    assert e["contact_runs"] == 1 and e["ends"] == {"home": 4, "period_limit": 2}
    # the pace: the median of each repeat's home over its own preview's; 1001's median repeat is not home
    assert e["pace"] == {1000: pytest.approx(np.median([40 / 40, 70 / 41, 45 / 42]))}
    assert e["home_median_T"] == 45 and e["t_total_median_T"] == pytest.approx(36)
    text = (tmp_path / "summary.md").read_text()
    assert "| mpc | 1/2 (4/6 runs) |" in text and "median of its 3 runs" in text
    # a team's bells: the runs and states within two cells of each other, and the least gap
    assert (e["bell_contact_runs"], e["bell_contact_states"], e["min_bell_spacing_d0"]) == (2, 6, pytest.approx(0.2))
    assert "| 2, 6 (0.200) |" in text
    assert f"| 1001 | 40 | 85 ({np.median([80 / 40, 90 / 41, 85 / 42]):.2f}); 80/90/85 | -; 30/-/- |" in text
    runs_csv = (tmp_path / "runs.csv").read_text().splitlines()
    assert runs_csv[0].startswith("family,split,index,seed,run,controller") and len(runs_csv) == 13


def test_an_evaluation_repeats_every_instance_from_jittered_starts(tmp_path):
    """--runs 3: repeat 0 as the suite draws it, repeats 1 and 2 moved at most 0.05 d0 and turned at most
    2 degrees, each its own reproducible draw; a later call with the same runs runs nothing again."""
    from jellymission.mission.jitter import repeat
    from jellymission.suites.evaluate import read_run

    settings = Evaluation(suite=TINY, families=["single_obstacle"], runs=3, periods=0.5)
    summary = evaluate(["heading"], tmp_path, settings)
    assert summary["ran_now"] == 3
    entry = summary["families"]["single_obstacle"]["controllers"]["heading"]
    assert (entry["runs"], entry["repeats"], entry["repeat_runs"]) == (1, 3, 3)
    suite = load_suite(TINY)
    drawn = settings.mission(suite, "single_obstacle", 1000)
    records = [read_run(tmp_path / "runs" / f"single_obstacle__1000__heading{s}.json") for s in ("", "__run1", "__run2")]
    assert records[0]["mission"] == drawn and [r["run"] for r in records] == [0, 1, 2]
    for k, r in enumerate(records[1:], start=1):
        assert r["mission"] == repeat(drawn, k, suite.base_dir)
        moved = np.subtract(r["mission"]["swimmer"]["start"], drawn["swimmer"]["start"])
        turned = r["mission"]["swimmer"]["heading"] - drawn["swimmer"]["heading"]
        assert 0 < np.hypot(*moved) <= 0.05 * D0 and 0 < abs(turned) <= 2.0
        assert r["track"][0] != records[0]["track"][0]
    assert records[1]["mission"] != records[2]["mission"]
    assert evaluate(["heading"], tmp_path, settings)["ran_now"] == 0
    one = evaluate(["heading"], tmp_path, Evaluation(suite=TINY, families=["single_obstacle"], periods=0.5))
    assert one["ran_now"] == 0 and one["families"]["single_obstacle"]["controllers"]["heading"]["repeats"] == 1


def test_a_near_pass_is_a_target_come_within_1_5_d0_and_then_left_behind():
    """passed_target on drawn tracks, and on two recorded runs of the held-out passage 2002: route-mpc-near
    passed the target 1.07 d0 off, came about and arrived (docs/results.md), mpc went straight in."""
    from jellymission.mission.summary import passed_target
    from jellymission.suites.evaluate import near_pass, read_run

    target = np.zeros(2)
    line = lambda y0, y1, x: np.column_stack([np.full(40, x), np.linspace(y0, y1, 40)]) * D0
    assert not passed_target(line(-8, -0.9, 0.0), target)  # straight in to arrival
    assert passed_target(line(-8, 8, 1.1), target)  # abeam at 1.1 d0, and on
    assert not passed_target(line(-8, 8, 1.6), target)  # never within 1.5 d0
    angle = np.linspace(0, 4 * np.pi, 80)
    circling = (1.2 + 0.1 * np.sin(5 * angle))[:, None] * np.column_stack([np.cos(angle), np.sin(angle)]) * D0
    assert not passed_target(circling, target)  # round it, never 0.3 d0 farther than it had been
    runs = ROOT / "docs" / "suite-runs" / "held-route-mpc-near" / "runs"
    assert near_pass(read_run(runs / "passage__2002__route-mpc-near.json"))
    assert not near_pass(read_run(runs / "passage__2002__mpc.json"))
