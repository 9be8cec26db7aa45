"""heliman_env/io.py: the run folder's promises under concurrency and kills (real processes, real SIGKILL),
folders created meanwhile, `--out .`, symbolic links, unwritable places; atomic files and the pre-check of
an output file."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from heliman_env.errors import HeliManInputError, OutputError, OutputExistsError
from heliman_env.io import RunFolder, check_output_file, write_json
from tests import ROOT


def names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def child(code: str) -> subprocess.Popen:
    """A Python process running `code` with the worktree's heliman_env; its stdin and stdout are pipes."""
    prelude = f"import sys; sys.path.insert(0, {str(ROOT)!r})\n"
    return subprocess.Popen([sys.executable, "-c", prelude + textwrap.dedent(code)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for(proc: subprocess.Popen, word: str) -> None:
    line = proc.stdout.readline()
    assert line.strip() == word, (line, proc.stderr.read() if proc.poll() is not None else "")


HOLD = """
    import time
    from heliman_env.io import RunFolder
    with RunFolder({out!r}) as staging:
        (staging / "theirs.txt").write_text("x")
        print("ready", flush=True)
        time.sleep(60)
"""


def test_a_second_run_cannot_claim_a_folder_another_run_is_writing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    holder = child(HOLD.format(out=str(out)))
    try:
        wait_for(holder, "ready")
        with pytest.raises(OutputExistsError, match=rf"being written by another run \(pid {holder.pid} "):
            RunFolder(out)
        with pytest.raises(OutputExistsError, match="another run"):
            RunFolder(out, force=True)  # force replaces a finished run, never a running one
    finally:
        holder.kill()
        holder.wait()
    assert not out.exists()


def test_a_killed_runs_lock_and_staging_folder_do_not_outlive_it(tmp_path: Path) -> None:
    out = tmp_path / "out"
    holder = child(HOLD.format(out=str(out)))
    wait_for(holder, "ready")
    holder.send_signal(signal.SIGKILL)
    holder.wait()
    left = [n for n in names(tmp_path) if ".staging-" in n]
    assert len(left) == 1 and left[0].split("-")[-2] == str(holder.pid), names(tmp_path)
    with RunFolder(out) as staging:  # the kernel dropped the dead run's lock; its staging folder is removed
        (staging / "mine.txt").write_text("y")
    assert names(tmp_path) == ["out"] and names(out) == ["mine.txt"]


def test_a_staging_folder_of_a_live_run_is_kept(tmp_path: Path) -> None:
    from heliman_env.io import _host

    live = tmp_path / f".out.staging-{_host()}-{os.getppid()}-0000aaaa"  # our parent is alive
    live.mkdir()
    with RunFolder(tmp_path / "out"):
        pass
    assert live.is_dir()


KILL_AT_RENAME = """
    import os, signal
    import heliman_env.io as io
    from heliman_env.io import RunFolder
    real, calls = os.rename, []
    def rename(a, b):
        real(a, b)
        calls.append(b)
        if len(calls) == {n}:
            os.kill(os.getpid(), signal.SIGKILL)
    io.os.rename = rename
    with RunFolder({out!r}, force=True) as staging:
        (staging / "new.txt").write_text("new run")
"""


@pytest.mark.parametrize("killed_after", [1, 2])
def test_a_kill_between_the_renames_is_recovered(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 killed_after: int) -> None:
    """Killed after renaming the old folder aside (1) the previous run is restored; after putting the new one
    in place (2) the new one stays and the old one is removed."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("previous run")
    proc = child(KILL_AT_RENAME.format(out=str(out), n=killed_after))
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    olds = [n for n in names(tmp_path) if n.startswith(".out.old-")]
    assert len(olds) == 1
    assert out.exists() == (killed_after == 2)
    RunFolder(out, force=True)  # opening it recovers
    assert [n for n in names(tmp_path) if not n.startswith(".out.staging-")] == ["out"]
    assert names(out) == (["old.txt"] if killed_after == 1 else ["new.txt"])
    if killed_after == 1:
        assert "restored" in capsys.readouterr().err


def test_a_rerun_without_force_after_a_kill_between_the_renames_leaves_no_staging_folder(tmp_path: Path) -> None:
    """The rerun is refused (the restored folder exists), but the dead run's staging folder is gone."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("previous run")
    proc = child(KILL_AT_RENAME.format(out=str(out), n=1))
    proc.wait()
    assert any(".staging-" in n for n in names(tmp_path))
    with pytest.raises(OutputExistsError, match="use --force"):
        RunFolder(out)
    assert names(tmp_path) == ["out"] and names(out) == ["old.txt"]


FORCE_RUN_WAITING = """
    import sys
    from heliman_env.errors import OutputExistsError
    from heliman_env.io import RunFolder
    try:
        with RunFolder({out!r}, force=True) as staging:
            (staging / "new.txt").write_text("new run")
            print("ready", flush=True)
            sys.stdin.readline()
        print("published", flush=True)
    except OutputExistsError as exc:
        print("refused", exc, flush=True)
"""


def replace_on_the_same_inode(out: Path) -> None:
    """rm -rf OUT; mkdir OUT (as a shell would), until the filesystem gives the new folder the old inode (ext4
    soon does; 1000 tries), then a file of the user's in it."""
    inode = os.stat(out).st_ino
    shutil.rmtree(out)
    out.mkdir()
    for _ in range(1000):
        if os.stat(out).st_ino == inode:
            break
        out.rmdir()
        out.mkdir()
    (out / "user.txt").write_text("user")


@pytest.mark.parametrize("meanwhile", [
    replace_on_the_same_inode,
    lambda out: (out / "user.txt").write_text("user"),  # a file added to the folder being replaced
    lambda out: (out / "old.txt").write_text("changed"),  # a file of it rewritten
], ids=["replaced", "file-added", "file-rewritten"])
def test_force_never_deletes_what_another_process_writes_during_the_run(tmp_path: Path, meanwhile) -> None:
    """A --force run replaces the folder it found, not one that another process replaced or wrote into while
    it ran (real processes: the run waits inside its claim while this process changes the folder)."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("old")
    run = child(FORCE_RUN_WAITING.format(out=str(out)))
    try:
        wait_for(run, "ready")
        meanwhile(out)
        expected = names(out)
        content = {n: (out / n).read_text() for n in expected}
        stdout, stderr = run.communicate("go\n", timeout=60)
    finally:
        run.kill()
        run.wait()
    assert stdout.startswith("refused") and "left untouched" in stdout, (stdout, stderr)
    assert names(out) == expected and {n: (out / n).read_text() for n in expected} == content
    aside = [p for p in tmp_path.iterdir() if p.name.startswith("out.new-")]
    assert len(aside) == 1 and names(aside[0]) == ["new.txt"]
    assert sorted(names(tmp_path)) == sorted(["out", aside[0].name])


def test_a_new_folder_on_the_old_inode_is_told_apart_by_its_content(tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """The replaced-folder case above without relying on the filesystem: the new folder reports the old
    folder's device and inode, as a reused inode does."""
    import heliman_env.io as io

    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("old")
    folder = RunFolder(out, force=True)
    claimed = io._identity(out)
    real = io._identity
    monkeypatch.setattr(io, "_identity", lambda p: claimed if Path(p) == out and real(p) else real(p))
    with pytest.raises(OutputExistsError, match="left untouched"):
        with folder as staging:
            (staging / "new.txt").write_text("new")
            shutil.rmtree(out)
            out.mkdir()
            (out / "user.txt").write_text("user")
    assert names(out) == ["user.txt"]


def test_force_still_replaces_a_folder_nobody_touched_in_another_process(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "sub").mkdir()
    (out / "sub" / "old.txt").write_text("old")
    run = child(FORCE_RUN_WAITING.format(out=str(out)))
    try:
        wait_for(run, "ready")
        stdout, stderr = run.communicate("go\n", timeout=60)
    finally:
        run.kill()
        run.wait()
    assert stdout.strip() == "published", (stdout, stderr)
    assert names(tmp_path) == ["out"] and names(out) == ["new.txt"]


def test_entries_written_into_the_replaced_folder_after_its_check_are_kept(tmp_path: Path,
                                                                           capsys: pytest.CaptureFixture[str]) -> None:
    """What --force removes is exactly what the folder held when the run noted it."""
    from heliman_env.io import remove_noted, snapshot

    old = tmp_path / ".out.old-1-2"
    (old / "sub").mkdir(parents=True)
    (old / "sub" / "a.txt").write_text("a")
    (old / "b.txt").write_text("b")
    noted = snapshot(old)
    (old / "sub" / "late.txt").write_text("late")
    remove_noted(old, noted)
    kept = [p for p in tmp_path.iterdir() if p.name.startswith("out.kept-")]
    assert len(kept) == 1 and names(tmp_path) == [kept[0].name]
    assert [str(p.relative_to(kept[0])) for p in sorted(kept[0].rglob("*"))] == ["sub", "sub/late.txt"]
    assert "are kept" in capsys.readouterr().err


@pytest.mark.parametrize("given", ["loop", "n" * 300, "deep"])
def test_an_output_folder_that_cannot_exist_is_one_output_error_naming_it(tmp_path: Path, given: str) -> None:
    """A loop of symbolic links, a name longer than the filesystem takes (with room for the helper folders
    beside it), a path longer than the system takes."""
    (tmp_path / "loop").symlink_to(tmp_path / "loop2")
    (tmp_path / "loop2").symlink_to(tmp_path / "loop")
    path = tmp_path / ("/".join(["d" * 200] * 25) if given == "deep" else given)
    with pytest.raises(OutputError, match="--out") as err:
        RunFolder(path, force=True)
    assert len(str(err.value)) < 400
    assert sorted(names(tmp_path)) == ["loop", "loop2"]


def test_an_old_folder_next_to_someone_elses_folder_is_kept(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "someone.txt").write_text("theirs")
    old = tmp_path / ".out.old-1-2"  # replaced by a folder that is not `out` (another device and inode)
    old.mkdir()
    (old / "previous.txt").write_text("previous")
    RunFolder(out, force=True)
    assert (old / "previous.txt").is_file() and (out / "someone.txt").is_file()
    assert "is kept" in capsys.readouterr().err


def test_a_folder_created_during_the_run_is_never_deleted(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with pytest.raises(OutputExistsError, match=r"left untouched; this run's outputs are in .*out\.new-"):
        with RunFolder(out, force=True) as staging:
            (staging / "mine.txt").write_text("mine")
            out.mkdir()
            (out / "theirs.txt").write_text("theirs")
    assert names(out) == ["theirs.txt"]
    aside = [p for p in tmp_path.iterdir() if p.name.startswith("out.new-")]
    assert len(aside) == 1 and names(aside[0]) == ["mine.txt"]


def test_an_empty_folder_filled_during_the_run_is_kept_without_force(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(OutputExistsError, match="filled by someone else"):
        with RunFolder(out) as staging:
            (staging / "mine.txt").write_text("mine")
            (out / "theirs.txt").write_text("theirs")
    assert names(out) == ["theirs.txt"]


def test_force_replaces_the_old_folder_and_leaves_nothing_else(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("old")
    with pytest.raises(OutputExistsError, match="use --force"):
        RunFolder(out)
    with RunFolder(out, force=True) as staging:
        (staging / "new.txt").write_text("new")
    assert names(tmp_path) == ["out"] and names(out) == ["new.txt"]


@pytest.mark.parametrize("given", [".", "..", "/", ""])
def test_the_current_folder_a_parent_or_a_root_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                          given: str) -> None:
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    with pytest.raises(OutputError, match=r"--out"):
        RunFolder(given, force=True)
    assert names(tmp_path) == ["work"] and names(work) == []


def test_a_symbolic_link_is_followed_and_stays_a_link(tmp_path: Path) -> None:
    real = tmp_path / "real"
    real.mkdir()
    (real / "old.txt").write_text("old")
    link = tmp_path / "link"
    link.symlink_to(real)
    with RunFolder(link, force=True) as staging:
        (staging / "new.txt").write_text("new")
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert names(real) == ["new.txt"] and names(tmp_path) == ["link", "real"]
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere")
    with pytest.raises(OutputError, match=r"symbolic link.*does not exist"):
        RunFolder(dangling)


def test_an_unwritable_place_is_an_output_error_naming_it(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("a file, not a folder")
    with pytest.raises(OutputError, match=r"cannot write .*file") as err:
        RunFolder(blocker / "out")
    assert isinstance(err.value, HeliManInputError) and isinstance(err.value, OSError)
    with pytest.raises(OutputExistsError, match="is an existing file"):
        RunFolder(blocker)
    with pytest.raises(OutputError, match="cannot write"):
        write_json(blocker / "x.json", {})
    with pytest.raises(OutputError, match="cannot write"):
        check_output_file(blocker / "speed.json")
    with pytest.raises(OutputError, match="is a folder"):
        check_output_file(tmp_path)
    assert check_output_file(tmp_path / "new" / "speed.json") == tmp_path / "new" / "speed.json"
    assert names(tmp_path) == ["file", "new"] and names(tmp_path / "new") == []


def test_a_failed_run_leaves_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match="boom"):
        with RunFolder(out) as staging:
            (staging / "half.txt").write_text("half")
            raise RuntimeError("boom")
    assert names(tmp_path) == []


def test_two_processes_racing_for_one_folder_never_both_own_it(tmp_path: Path) -> None:
    """Four processes start together for the same folder: exactly one publishes, the others are refused."""
    out = tmp_path / "out"
    code = """
        import sys, time
        from heliman_env.errors import OutputExistsError
        from heliman_env.io import RunFolder
        time.sleep(max(0.0, {start} - time.time()))
        try:
            with RunFolder({out!r}) as staging:
                (staging / "owner.txt").write_text(str({k}))
                time.sleep(0.5)
            print("published", flush=True)
        except OutputExistsError:
            print("refused", flush=True)
    """
    start = time.time() + 8.0  # after every child has imported heliman_env, even on a loaded machine
    procs = [child(code.format(out=str(out), k=k, start=start)) for k in range(4)]
    results = [p.communicate(timeout=60)[0].strip() for p in procs]
    assert sorted(results).count("published") == 1, results
    assert names(tmp_path) == ["out"] and names(out) == ["owner.txt"]
