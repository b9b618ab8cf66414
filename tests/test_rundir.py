"""Output folders under faults: a second writer, a dead holder, an unusable --out, damaged checkpoints
and files, a crash mid-checkpoint, SIGTERM."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from jellymission import rundir
from jellymission.errors import ConfigError
from jellymission.rundir import Checkpoints, FolderBusy, Terminated, check_out, hold


def _holder(folder):
    """Another process holding `folder`'s lock until its stdin closes (or it is killed)."""
    code = textwrap.dedent(f"""
        import sys
        from jellymission.rundir import hold
        with hold({str(folder)!r}, "jellymission run m.yaml"):
            print("held", flush=True)
            sys.stdin.read()
    """)
    p = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert p.stdout.readline() == "held\n"
    return p


def test_a_second_writer_is_refused_and_changes_nothing(tmp_path):
    p = _holder(tmp_path / "out")
    try:
        before = sorted(os.listdir(tmp_path / "out")), (tmp_path / "out" / ".lock").read_bytes()
        with pytest.raises(FolderBusy) as refused, hold(tmp_path / "out", "jellymission run other.yaml"):
            pytest.fail("two holders")
        message = str(refused.value)
        assert f"pid {p.pid}" in message and str(tmp_path / "out") in message and "m.yaml" in message
        assert "\n" not in message and isinstance(refused.value, ConfigError)
        assert (sorted(os.listdir(tmp_path / "out")), (tmp_path / "out" / ".lock").read_bytes()) == before
    finally:
        p.communicate("")
    with hold(tmp_path / "out", "next"):  # released when the holder ends
        assert json.loads((tmp_path / "out" / ".lock").read_text())["pid"] == os.getpid()


def test_a_holder_killed_by_sigkill_leaves_no_lock_behind(tmp_path):
    p = _holder(tmp_path / "out")
    p.kill()
    p.wait()
    assert (tmp_path / "out" / ".lock").read_text()  # its record is still there: only the flock went
    with hold(tmp_path / "out", "after the crash") as lock:
        assert json.loads(lock.read_text())["command"] == "after the crash"
    p.stdin.close()
    p.stdout.close()


def test_a_lock_beside_a_file_output(tmp_path):
    lock = tmp_path / "data.npz.lock"
    with hold(tmp_path / "data.npz", "collect", lock=lock), pytest.raises(FolderBusy, match="data.npz"), \
            hold(tmp_path / "data.npz", "collect", lock=lock):
        pass
    assert not (tmp_path / "data.npz").exists()


def _tree(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


def test_an_out_that_is_a_file_or_lies_under_one_is_refused_and_nothing_is_made(tmp_path):
    (tmp_path / "somefile").write_text("x")
    (tmp_path / "folder").mkdir()
    before = _tree(tmp_path)
    for path, kind, words in [(tmp_path / "somefile", "folder", "not a folder"),
                              (tmp_path / "somefile" / "sub", "folder", "is a file"),
                              (tmp_path / "somefile" / "sub" / "data.npz", "file", "is a file"),
                              (tmp_path / "folder", "file", "is a folder")]:
        with pytest.raises(ConfigError, match=words) as refused:
            check_out(path, kind=kind)
        assert str(refused.value).startswith(f"--out {path}:") and "\n" not in str(refused.value)
    assert _tree(tmp_path) == before
    assert (tmp_path / "somefile").read_text() == "x"
    assert check_out(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert check_out(tmp_path / "folder" / "data.npz", "--dataset", kind="file").name == "data.npz"
    assert _tree(tmp_path) == before


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_an_out_in_a_read_only_folder_is_refused(tmp_path):
    (tmp_path / "ro").mkdir()
    (tmp_path / "ro").chmod(0o555)
    try:
        with pytest.raises(ConfigError, match="not writable"):
            check_out(tmp_path / "ro" / "out")
        with pytest.raises(ConfigError, match="not writable"):
            check_out(tmp_path / "ro")
        assert not (tmp_path / "ro" / "out").exists()
    finally:
        (tmp_path / "ro").chmod(0o755)


# --- checkpoints ----------------------------------------------------------------------------------
def _writers(value):
    # a writer with a companion file, as Swimmer.save writes PATH and PATH.swimmer.npz
    def body(path):
        np.savez(path, x=np.full(1000, value))
        np.savez(f"{path}.swimmer.npz", y=np.array(value))

    return {"body.npz": body, "state.json": lambda path: path.write_text(json.dumps({"value": value}))}


def _two_generations(folder, warnings):
    c = Checkpoints(folder, warn=warnings.append)
    c.write(10, _writers(1.0), {"t_over_T": 1.0})
    c.write(20, _writers(2.0), {"t_over_T": 2.0})
    return c


def test_checkpoints_keep_the_newest_two_and_read_back_their_files(tmp_path):
    warnings = []
    c = _two_generations(tmp_path, warnings)
    c.write(30, _writers(3.0), {"t_over_T": 3.0})
    assert c.generations() == [30, 20]
    assert sorted(os.listdir(tmp_path)) == ["0000020", "0000030", "manifest-0000020.json", "manifest-0000030.json"]
    got = c.latest()
    assert got.generation == 30 and got.meta == {"t_over_T": 3.0} and warnings == []
    assert set(got.paths) == {"body.npz", "body.npz.swimmer.npz", "state.json"}
    assert float(np.load(got.paths["body.npz.swimmer.npz"])["y"]) == 3.0
    assert oct(got.paths["body.npz"].stat().st_mode & 0o777) == "0o644"


def _truncate(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _flip_bit(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x10
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("damage", [_truncate, _flip_bit])
def test_a_damaged_newest_generation_falls_back_to_the_previous_with_one_warning(tmp_path, damage):
    warnings = []
    c = _two_generations(tmp_path, warnings)
    damage(tmp_path / "0000020" / "body.npz")
    got = c.latest()
    assert got.generation == 10 and got.meta == {"t_over_T": 1.0}
    assert float(np.load(got.paths["body.npz"])["x"][0]) == 1.0
    assert len(warnings) == 1 and "\n" not in warnings[0]
    assert "generation 20 is damaged" in warnings[0] and "resuming from generation 10" in warnings[0]


def test_a_damaged_manifest_falls_back_too(tmp_path):
    warnings = []
    c = _two_generations(tmp_path, warnings)
    _truncate(tmp_path / "manifest-0000020.json")
    assert c.latest().generation == 10 and "manifest is unreadable" in warnings[0]


def test_unverified_latest_sees_truncation_but_not_a_flipped_bit(tmp_path):
    warnings = []
    c = _two_generations(tmp_path, warnings)
    _flip_bit(tmp_path / "0000020" / "state.json")
    assert c.latest(verify=False).generation == 20
    _truncate(tmp_path / "0000020" / "state.json")
    assert c.latest(verify=False).generation == 10


def test_every_generation_damaged_is_one_line_error_and_none_is_none(tmp_path):
    assert Checkpoints(tmp_path / "nothing").latest() is None
    c = _two_generations(tmp_path, [])
    _truncate(tmp_path / "0000020" / "body.npz.swimmer.npz")
    _flip_bit(tmp_path / "0000010" / "state.json")
    with pytest.raises(ConfigError) as refused:
        c.latest()
    message = str(refused.value)
    assert "\n" not in message and "generation 20" in message and "generation 10" in message
    assert str(tmp_path) in message


def test_a_crash_mid_checkpoint_leaves_the_earlier_generations_intact(tmp_path):
    warnings = []
    c = _two_generations(tmp_path, warnings)
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}

    def dies_midway(path):
        path.write_bytes(b"half a state")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        c.write(30, {"body.npz": _writers(3.0)["body.npz"], "state.json": dies_midway}, {"t_over_T": 3.0})
    assert {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()} == before
    assert c.latest().generation == 20 and warnings == []
    # a kill that left the private folder behind (no chance to clean up) is no generation either
    (tmp_path / ".partial-0000030").mkdir()
    (tmp_path / ".partial-0000030" / "body.npz").write_bytes(b"junk")
    assert c.latest().generation == 20
    c.write(30, _writers(3.0), {})
    assert sorted(os.listdir(tmp_path))[:2] == ["0000020", "0000030"] and not (tmp_path / ".partial-0000030").exists()


def test_writing_after_resuming_from_an_older_generation_drops_the_abandoned_newer_one(tmp_path):
    warnings = []
    c = _two_generations(tmp_path, warnings)
    _truncate(tmp_path / "0000020" / "body.npz")
    assert c.latest().generation == 10
    c.write(15, _writers(1.5), {})
    assert c.generations() == [15, 10] and not (tmp_path / "0000020").exists()
    assert c.latest().generation == 15 and len(warnings) == 1


# --- single files ---------------------------------------------------------------------------------
def test_a_damaged_or_unrecorded_single_file_reads_as_missing(tmp_path):
    path = tmp_path / "case.json"
    assert rundir.read_verified(path) is None
    rundir.write_verified(path, b'{"trace": [1.0, 2.0]}')
    assert rundir.read_verified(path) == b'{"trace": [1.0, 2.0]}'
    assert (tmp_path / "case.json.sha256").read_text().endswith("  case.json\n")  # sha256sum -c reads it
    _flip_bit(path)
    assert rundir.read_verified(path) is None
    rundir.write_verified(path, b"again")
    (tmp_path / "case.json.sha256").unlink()
    assert rundir.read_verified(path) is None
    info = {"size": 5, "sha256": rundir.sha256_file(path)}
    assert rundir.file_damage(path, **info) is None
    assert "bytes" in rundir.file_damage(path, 4, info["sha256"])
    assert "missing" in rundir.file_damage(tmp_path / "gone", **info)


# --- SIGTERM --------------------------------------------------------------------------------------
def test_sigterm_is_an_interrupt_inside_and_the_old_handler_returns_outside(tmp_path):
    previous = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Terminated) as stopped, rundir.terminate_as_interrupt():
        assert signal.getsignal(signal.SIGTERM) is not previous
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(2)  # the handler runs here at the latest
        pytest.fail("SIGTERM did not interrupt")
    assert isinstance(stopped.value, KeyboardInterrupt)
    assert signal.getsignal(signal.SIGTERM) is previous
    assert rundir.exit_code(stopped.value) == 143 and rundir.exit_code(KeyboardInterrupt()) == 130


def test_sigterm_runs_the_ctrl_c_path_of_a_process(tmp_path):
    code = textwrap.dedent("""
        import sys, time
        from jellymission.rundir import exit_code, terminate_as_interrupt
        try:
            with terminate_as_interrupt():
                print("ready", flush=True)
                time.sleep(30)
        except KeyboardInterrupt as e:
            print("interrupted; continue with --resume", file=sys.stderr)
            sys.exit(exit_code(e))
    """)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert p.stdout.readline() == "ready\n"
    p.terminate()
    _, err = p.communicate(timeout=10)
    assert p.returncode == 143 and err == "interrupted; continue with --resume\n"


def test_a_pool_stopped_by_an_interrupt_leaves_no_worker_running():
    """run_jobs with workers: when storing a result raises (as Ctrl-C or SIGTERM would), the job still under
    way is stopped, not left to run on after the command ends."""
    import multiprocessing

    from jellymission.runs import run_jobs

    def store(_):
        raise Terminated("stop")

    started = time.perf_counter()
    with pytest.raises(Terminated):
        run_jobs(time.sleep, [0, 60], store, workers=2)
    assert time.perf_counter() - started < 30
    deadline = time.perf_counter() + 10
    while multiprocessing.active_children() and time.perf_counter() < deadline:
        time.sleep(0.1)
    assert not multiprocessing.active_children()
