"""Data campaigns on a coarse grid: the campaign file at the door, seeding independent of workers (process
pool and Dask LocalCluster give the same rows), resume after SIGKILL, growing a campaign."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from jellymission.cli import main
from jellymission.learning import campaign as campaigns
from jellymission.learning import dataset

TINY = """name: tiny
seed: 7
episodes: {episodes}
decisions: {decisions}
solver: {{box: 0.8, resolution: 8, stepping: fast}}
start: {{margin_d0: 2.5}}
"""


def write(tmp_path: Path, episodes=3, decisions=2, name="c.yaml") -> Path:
    path = tmp_path / name
    path.write_text(TINY.format(episodes=episodes, decisions=decisions))
    return path


def rows_of(path: Path) -> list[np.ndarray]:
    return [e.rows for e in dataset.load(path).episodes]


@pytest.fixture(scope="module")
def unbroken(tmp_path_factory):
    """A 4-episode campaign run through in one go on the process pool."""
    tmp = tmp_path_factory.mktemp("unbroken")
    out = tmp / "d.h5"
    campaigns.collect(write(tmp, episodes=4, decisions=3), out, workers=1)
    return out


def test_dataset_holds_rows_and_provenance(unbroken):
    data = dataset.load(unbroken)
    assert [e.index for e in data.episodes] == [0, 1, 2, 3]
    assert [e.world["kind"] for e in data.episodes] == ["open", "wall", "cylinder", "open"]
    assert all(e.rows.shape == (4, 18) and e.rows.dtype == np.float64 for e in data.episodes)
    a = data.attrs
    assert a["stepping"] == "fast" and a["coupling"] == "predicted" and a["dt"] == 1e-2 and a["grid"] == 64
    assert "seed: 7" in a["campaign_yaml"] and a["seed"] == 7 and "h5py" in a["versions"]
    # actions are held for the whole period: the chosen action of quarters 1-3 is quarter 0's
    for e in data.episodes:
        assert np.all(e.rows[1:, 3] == e.rows[1, 3])


def test_dask_cluster_gives_the_pool_rows(tmp_path, unbroken):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        out = campaigns.collect(write(tmp_path, episodes=4, decisions=3), tmp_path / "d.h5", cluster=cluster.scheduler_address)
    for a, b in zip(rows_of(out), rows_of(unbroken), strict=True):
        assert np.array_equal(a, b)


def test_sigkill_mid_campaign_then_resume_equals_unbroken(tmp_path, unbroken):
    campaign = write(tmp_path, episodes=4, decisions=3)
    out = tmp_path / "d.h5"
    cmd = [sys.executable, "-m", "jellymission.cli", "collect", str(campaign), "--out", str(out), "--workers", "1",
           "--no-progress"]
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    proc = subprocess.Popen(cmd, env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    parts = dataset.parts_dir(out)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(parts.glob("episode_*.h5"))) < 1:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the campaign and its pool worker, mid-way through episode 1
    proc.wait()
    kept = sorted(p.name for p in parts.glob("episode_*.h5"))
    assert 1 <= len(kept) < 4 and not out.exists()
    stamps = {p: (parts / p).stat().st_mtime_ns for p in kept}
    assert main(["collect", str(campaign), "--out", str(out), "--workers", "1", "--resume", "--no-progress"]) == 0
    assert {p: (parts / p).stat().st_mtime_ns for p in kept} == stamps  # finished episodes were not redone
    got = rows_of(out)
    assert len(got) == 4
    for a, b in zip(got, rows_of(unbroken), strict=True):
        assert np.array_equal(a, b)


def test_existing_output_needs_resume_and_a_campaign_grows(tmp_path, capsys):
    small = write(tmp_path, episodes=1, decisions=1)
    out = tmp_path / "d.h5"
    assert main(["collect", str(small), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    assert main(["collect", str(small), "--out", str(out), "--workers", "1", "--no-progress"]) == 2
    assert "--resume" in capsys.readouterr().err
    bigger = write(tmp_path, episodes=2, decisions=1, name="c2.yaml")
    assert main(["collect", str(bigger), "--out", str(out), "--workers", "1", "--resume", "--no-progress"]) == 0
    assert len(dataset.load(out).episodes) == 2
    other = tmp_path / "c3.yaml"
    other.write_text(TINY.format(episodes=2, decisions=2))  # another campaign: different episodes
    assert main(["collect", str(other), "--out", str(out), "--resume", "--no-progress"]) == 2
    assert "another campaign" in capsys.readouterr().err


def test_a_dataset_without_its_parts_grows_with_resume(tmp_path, unbroken):
    """A committed dataset has no parts beside it: --resume takes its episodes as done (not rerun: the
    wall time each episode recorded is kept) and adds the new ones, as an unbroken campaign has them."""
    import shutil

    import h5py

    out = tmp_path / "d.h5"
    campaigns.collect(write(tmp_path, episodes=2, decisions=3), out, workers=1)
    shutil.rmtree(dataset.parts_dir(out))
    with h5py.File(out, "r") as f:
        before = [f["episodes"][k].attrs["seconds"] for k in sorted(f["episodes"])]
    assert main(["collect", str(write(tmp_path, episodes=4, decisions=3, name="c4.yaml")), "--out", str(out),
                 "--workers", "1", "--resume", "--no-progress"]) == 0
    with h5py.File(out, "r") as f:
        assert [f["episodes"][k].attrs["seconds"] for k in sorted(f["episodes"])][:2] == before
    for a, b in zip(rows_of(out), rows_of(unbroken), strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("text, field", [
    ("name: x\nseed: 1\nepisodes: 2\ndecisions: 4\nbogus: 1\n", "bogus"),
    ("name: x\nseed: 1\nepisodes: 0\ndecisions: 4\n", "episodes"),
    ("name: x\nseed: 1\nepisodes: 2\ndecisions: 4\nwall: {distance_d0: [3, 1]}\n", "wall"),
    ("name: x\nseed: 1\nepisodes: 2\ndecisions: 4\nsolver: {resolution: 12}\n", "solver.resolution"),
    ("name: x\nseed: 1\nepisodes: 2\ndecisions: 4\nactions: {hold_periods: [0, 2]}\n", "actions"),
    ("- just a list\n", "mapping"),
    ("name: [unclosed\n", "YAML"),
])
def test_bad_campaign_file_is_one_line_exit_2_nothing_written(tmp_path, capsys, text, field):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    out = tmp_path / "d.h5"
    assert main(["collect", str(path), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err
    assert not out.exists() and not dataset.parts_dir(out).exists()


@pytest.mark.parametrize("name", ["shipped", "steered", "cruise", "contact", "corners"])
def test_committed_datasets_were_made_from_their_campaign_files(name):
    """Each committed dataset records the campaign text and identity it was collected with: the file
    beside it must still describe it under the stepping it recorded. Under today's `fast` (one-solve
    coupling since these were collected with two) `collect --resume` refuses to grow it."""
    root = Path(__file__).resolve().parents[1] / "missions" / "campaigns"
    campaign, text = campaigns.load(root / f"{name}.yaml")
    with h5py.File(root / f"{name}.h5", "r") as f:
        recorded = (str(f.attrs["coupling"]), float(f.attrs["dt"]))
        assert f.attrs["campaign_identity"] == campaign.identity(recorded)
        assert (recorded == (campaign.solver.flow().coupling_scheme, campaign.solver.flow().step)) == (
            f.attrs["campaign_identity"] == campaign.identity())
        assert f.attrs["episodes"] == campaign.episodes and len(f["episodes"]) == campaign.episodes


def test_steered_periods_are_the_heading_rules_choice(tmp_path):
    """With steered: 1 every period's action is what the heading rule picks at its quarter 0, towards the
    episode's goal; and steered: 0 (the default) leaves a campaign's identity as it was."""
    from jellymission.controllers.heading import HeadingController

    text = TINY.format(episodes=1, decisions=8)
    plain, _ = campaigns.load(write(tmp_path, episodes=1, decisions=8))
    (tmp_path / "s.yaml").write_text(text + "actions: {steered: 1.0, goal_d0: [3, 4]}\n")
    steered, _ = campaigns.load(tmp_path / "s.yaml")
    (tmp_path / "z.yaml").write_text(text + "actions: {steered: 0.0}\n")
    assert campaigns.load(tmp_path / "z.yaml")[0].identity() == plain.identity() != steered.identity()
    result = campaigns.run_episode((steered.model_dump(mode="json"), 0))
    rows, goal = result["rows"], np.array(result["world"]["goal"])
    assert 3 * 0.1 <= np.hypot(*(goal - rows[0, 10:12])) <= 4 * 0.1 + 1e-9
    rule = HeadingController()
    for k in (0, 4):
        history = rows[:k + 1] if k else rows[[0, 0]]
        assert np.all(rows[k + 1:k + 5, 3] == rule.act(history, goal))


def test_corners_and_corridors_are_drawn_within_their_ranges():
    """A corner's bent wall lies within its distance range of the start, its arms at an angle within range;
    a corridor's side walls keep the start their clearance off, about half of them closed at one end. The
    boundary's sectors are a sensor's markers: their nearest is the exact nearest within a marker spacing."""
    from shapely.geometry import LineString, Point

    campaign, _ = campaigns.load(Path(__file__).resolve().parents[1] / "missions" / "campaigns" / "corners.yaml")
    closed = 0
    for i in range(24):
        world, start, heading, description = campaigns.episode_world(campaign, i, np.random.default_rng([3, i]))
        lines = [LineString(w) for w in description["walls"]]
        gaps = [line.distance(Point(start)) / 0.1 for line in lines]
        if description["kind"] == "corner":
            a, apex, b = np.array(lines[0].coords)
            angle = np.degrees(np.arccos(np.dot(a - apex, b - apex) / np.hypot(*(a - apex)) / np.hypot(*(b - apex))))
            assert 60 - 1e-6 <= angle <= 120 + 1e-6 and 0.75 <= gaps[0] <= 2.5
        else:
            assert description["kind"] == "corridor" and min(gaps) >= 0.75 - 1e-9
            closed += len(lines) == 1
        boundary = campaigns.nearest_boundary(description)
        exact = np.hypot(*(boundary(start[None]) - start)[0])
        assert boundary.sectors(start[None], np.array([heading]), 8).min() == pytest.approx(exact, abs=0.005)
    assert 3 <= closed <= 9
