"""Output files written so that nothing is lost or half-written: `atomic_file` (a temporary file renamed onto
the target), `write_json`, `check_output_file`, and `RunFolder` (a whole output folder claimed, staged and
then put in place, never overwriting an existing one without force, never deleting one it does not own).
The bottom of the import graph: standard library only.

How a RunFolder keeps its promises (OUT is the output folder, all helpers live beside it in its parent):

- The claim: `.OUT.lock`, held with an exclusive `flock` for the whole run. A second run for the same OUT
  cannot take it and stops before it runs (OutputExistsError naming the holder's pid); the kernel releases
  the lock when its holder dies, even by kill -9, so a dead run never blocks the next one. The lock file is
  removed at the end of the run.
- The staging folder `.OUT.staging-HOST-PID-TOKEN` names its owner. Under the claim, a staging folder of OUT
  whose owner (same host) is no longer alive is removed: what kill -9 leaves behind.
- Publishing: when the folder is opened (constructed), OUT's identity (device, inode, or absence) and, for
  an existing OUT, its snapshot are noted: every entry below it (links not followed) with its type, device,
  inode, size, modification and change times (the change time is set by the kernel on every write, rename
  or link, and cannot be set back). If OUT is no longer what it was (someone created or replaced it, or
  added, removed or changed anything in it), it is left untouched: the run's outputs go to `OUT.new-TOKEN`
  and OutputExistsError says so. A folder replaced by a new one that reuses the old inode is caught by its
  snapshot (its entries are new inodes with new change times). Otherwise an absent or empty OUT is
  replaced by one rename; an existing one (with force) is first renamed to `.OUT.old-DEV-INO`, DEV-INO
  being the identity of the staging folder about to replace it, its snapshot checked again there (once
  renamed, nothing reaches it by the path OUT), then the staging folder is renamed to OUT and the entries
  of the snapshot are removed from the old folder, one by one: anything else found there (written into
  it after the check) is kept, with a warning.
- Recovery (at the claim, before anything else): a `.OUT.old-DEV-INO` left by a run killed between the two
  renames is restored to OUT if OUT is missing (the killed run did not finish, so OUT keeps the previous
  complete run, as after any failure); removed if OUT is the folder DEV-INO (the replace had finished, only
  the clean-up was cut short); kept, with a warning, if OUT is some other folder (it may hold someone's data).
  Staging folders of dead runs (on this host) are removed at the same time, whether or not the new run
  goes on.
- `--out` must name a folder: `.`, `..`, `/` or any folder that holds the current directory are refused. A
  symbolic link is followed: the folder it points to is the output folder, the link itself stays; a loop of
  links, a name too long for the filesystem (with room for the helpers' names beside it) and an empty name
  are refused with an OutputError naming `--out`.
"""

from __future__ import annotations

import csv
import errno
import json
import os
import secrets
import shutil
import socket
import stat
import sys
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from .errors import OutputError, OutputExistsError

try:  # POSIX: a lock that the kernel releases when its holder dies
    import fcntl
except ImportError:  # pragma: no cover (Windows: an exclusive lock file, removed by its run)
    fcntl = None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _default_mode(path: Path, directory: bool) -> None:
    """Give a file or folder made by tempfile (0600 / 0700) the permissions a plain open() / mkdir() would
    have under the process umask, so a published run is as readable as any other file."""
    os.chmod(path, (0o777 if directory else 0o666) & ~_umask())


def _output_error(exc: OSError, what: str | Path) -> OutputError:
    """An OSError on writing outputs as the project's input error, naming the path."""
    where = exc.filename if exc.filename is not None else what
    return OutputError(exc.errno or 0, f"cannot write {str(where)!r}: {exc.strerror or exc}", str(where))


class atomic_file:
    """Context manager: yields a temporary path next to `path`, renamed onto it on success."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    def __enter__(self) -> Path:
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd, name = tempfile.mkstemp(prefix=f".{self.path.name}.", dir=self.path.parent)
        except OSError as exc:
            raise _output_error(exc, self.path) from exc
        os.close(fd)
        self.tmp = Path(name)
        _default_mode(self.tmp, directory=False)
        return self.tmp

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            try:
                os.replace(self.tmp, self.path)
            except OSError as err:
                self.tmp.unlink(missing_ok=True)
                raise _output_error(err, self.path) from err
            return
        self.tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise _output_error(exc, self.path) from exc


def check_output_file(path: str | Path) -> Path:
    """Check, before any work, that a file can be written at `path` (its folder is made if missing): raises
    OutputError naming the path otherwise. Nothing is left behind."""
    p = Path(path)
    if p.is_dir():
        raise OutputError(errno.EISDIR, f"cannot write {str(p)!r}: it is a folder; give a file name", str(p))
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{p.name}.", dir=p.parent)
    except OSError as exc:
        raise _output_error(exc, p) from exc
    os.close(fd)
    os.unlink(name)
    return p


def write_csv(path: Path, columns: Sequence[str], rows: Iterable[Iterable[float]]) -> None:
    """Write a table of numbers as CSV, atomically: a header of the column names, then each value as
    repr(float), which reads back bit for bit."""
    with atomic_file(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for row in rows:
            w.writerow([repr(float(v)) for v in row])


def write_columns_csv(path: Path, columns: dict[str, Sequence[float]]) -> None:
    """`write_csv` of a dict of equal-length columns (a history from `HistoryRecorder.to_arrays`)."""
    names = list(columns)
    write_csv(path, names, zip(*(columns[c] for c in names)))


def _json_value(value: Any) -> Any:
    """A value json cannot encode: numpy scalars and arrays (duck-typed by `tolist`, so that a numpy bool is
    written as true/false and a float64 as a number, not as the strings "True" or "1.0"), else its str."""
    return value.tolist() if hasattr(value, "tolist") else str(value)


def write_json(path: Path, data: dict[str, Any]) -> None:
    with atomic_file(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=_json_value) + "\n")


# ---------------------------------------------------------------------------------------------- run folders
def _host() -> str:
    return "".join(c for c in socket.gethostname() if c.isalnum() or c == ".") or "host"


def _alive(pid: int) -> bool:
    """True if a process with this pid exists (on this host)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    except OSError:  # pragma: no cover (an impossible pid)
        return False
    return True


def _identity(path: Path) -> tuple[int, int] | None:
    """(device, inode) of the folder entry at `path` (a link is not followed), None if there is none."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    return (st.st_dev, st.st_ino)


def _siblings(path: Path, prefix: str) -> list[Path]:
    """The entries beside `path` whose names start with `prefix` (no glob: a name may hold * or [)."""
    return [p for p in path.parent.iterdir() if p.name.startswith(prefix)]


def _warn(message: str) -> None:
    print(f"heliman: warning: {message}", file=sys.stderr)


HELPER_NAME_BYTES = 64
"""Room kept beside an output folder's name for its helpers' names (`.OUT.staging-HOST-PID-TOKEN`,
`.OUT.old-DEV-INO`, `.OUT.lock`, `OUT.new-TOKEN`): at most this many bytes more than OUT's own name (the
host name counted apart)."""


def _name_max(folder: Path) -> int:
    """The longest file name the filesystem of `folder` (or its nearest existing parent) takes, bytes."""
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):  # pragma: no cover (no pathconf: Windows)
        return 255


def resolve_output_folder(path: str | Path) -> Path:
    """The folder a run writes for `--out path`: absolute, a symbolic link followed (the link stays); refuses
    what cannot be replaced as a whole (the current folder or one holding it, a filesystem root), a loop of
    links, and a name too long for the filesystem with its helpers' names beside it."""
    if str(path) == "":
        raise OutputError(errno.EINVAL, "--out '': give an output folder", "")
    try:
        target = _resolve(Path(path))
        room = _name_max(target.parent) - HELPER_NAME_BYTES - len(_host().encode())
        size = len(os.fsencode(target.name))
        if size > room:
            raise OutputError(errno.ENAMETOOLONG, f"--out {short_text(path)!r}: the folder name is {size} bytes, at "
                                                  f"most {room} here (the filesystem's limit less room for the "
                                                  "helper folders beside it): give a shorter name", str(path))
        cwd = Path.cwd().resolve()
    except OutputError:
        raise
    except RuntimeError as exc:  # Path.resolve: a loop of symbolic links
        raise OutputError(errno.ELOOP, f"--out {short_text(path)!r}: {exc}: give a folder or a link to one",
                          str(path)) from None
    except OSError as exc:  # a name or path too long, a folder that cannot be searched, ...
        raise OutputError(exc.errno or errno.EINVAL, f"--out {short_text(path)!r}: {exc.strerror or exc}",
                          str(path)) from None
    if target == cwd or target in cwd.parents:
        raise OutputError(errno.EINVAL, f"--out {str(path)!r} is the current folder or holds it ({target}): a run "
                                        "replaces its output folder as a whole; give a new folder, e.g. runs/NAME",
                          str(path))
    return target


def short_text(path: str | Path, limit: int = 120) -> str:
    """A path as an error message shows it: cut to `limit` characters."""
    text = str(path)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _resolve(requested: Path) -> Path:
    if requested.is_symlink():
        target = requested.resolve()
        if not target.exists():
            raise OutputError(errno.ENOENT, f"--out {str(requested)!r} is a symbolic link to {str(target)!r}, which "
                                            "does not exist: create that folder or give another --out", str(requested))
        return target
    absolute = Path(os.path.abspath(requested))
    if absolute.name == "":
        raise OutputError(errno.EINVAL, f"--out {str(requested)!r} is a filesystem root: give a folder inside it",
                          str(requested))
    parent = absolute.parent
    return (parent.resolve() if parent.exists() else parent) / absolute.name


Entry = tuple[str, int, int, int, int, int, int]
"""An entry of a folder's snapshot: relative path, file type bits, device, inode, size, mtime_ns, ctime_ns."""


def snapshot(folder: Path) -> frozenset[Entry]:
    """Every entry below `folder` (recursively, symbolic links not followed) with what identifies its
    content: a file written, added, removed, renamed or replaced changes the snapshot (its change time is
    the kernel's). The folder's own times are not part of it (renaming it changes them)."""
    entries: list[Entry] = []
    stack = [(folder, "")]
    while stack:
        here, rel = stack.pop()
        with os.scandir(here) as it:
            for e in it:
                st = e.stat(follow_symlinks=False)
                name = f"{rel}{e.name}"
                entries.append((name, stat.S_IFMT(st.st_mode), st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns,
                                st.st_ctime_ns))
                if stat.S_ISDIR(st.st_mode):
                    stack.append((Path(e.path), f"{name}/"))
    return frozenset(entries)


class RunFolder:
    """An output folder written as a whole (see the module docstring): `with RunFolder(out, force) as
    staging:` claims `out`, yields the staging folder to write into and puts it in place when the block
    completes; after an error nothing of the run is left. An existing non-empty folder is kept unless
    force is given. Construction already checks the claim and the folder, so a run fails before it starts."""

    def __init__(self, path: str | Path, force: bool = False) -> None:
        self.requested = Path(path)
        self.path = resolve_output_folder(path)
        self.force = bool(force)
        self._lock_fd: int | None = None
        self.staging: Path | None = None
        self._claim()
        try:
            self._recover()
            self._clean_stale()
            self._check()
            self._note()
        except OSError as exc:
            if isinstance(exc, OutputError):
                raise
            raise _output_error(exc, self.path) from exc
        finally:
            self._release()

    def _note(self) -> None:
        """What OUT is now (the folder this run may replace): its identity and, if it exists, its snapshot."""
        self._identity_at_claim = _identity(self.path)
        self._snapshot_at_claim = snapshot(self.path) if self._identity_at_claim is not None else frozenset()

    # ---------------------------------------------------------------- the claim
    @property
    def lock_path(self) -> Path:
        return self.path.with_name(f".{self.path.name}.lock")

    def _claim(self) -> None:
        """Take the lock of the folder (OutputExistsError if another live run holds it)."""
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            for _ in range(100):
                fd = self._open_lock()
                if fd is None:
                    holder = self._holder()
                    raise OutputExistsError(errno.EBUSY, f"output folder {str(self.path)!r} is being written by "
                                                         f"another run ({holder}, lock {self.lock_path}): wait for it "
                                                         "to finish or choose another --out", str(self.path))
                try:  # the lock file we locked must still be the one at the path (not unlinked by its last owner)
                    if os.fstat(fd).st_ino == os.stat(self.lock_path).st_ino:
                        os.ftruncate(fd, 0)
                        os.write(fd, f"pid {os.getpid()} on {_host()}\n".encode())
                        self._lock_fd = fd
                        return
                except FileNotFoundError:
                    pass
                os.close(fd)
            raise OutputExistsError(errno.EBUSY, f"output folder {str(self.path)!r}: could not take its lock "
                                                 f"{self.lock_path}", str(self.path))
        except OutputError:
            raise
        except OSError as exc:
            raise _output_error(exc, self.path) from exc

    def _open_lock(self) -> int | None:
        """An open, locked descriptor of the lock file, or None if another process holds it."""
        if fcntl is None:  # pragma: no cover
            try:
                return os.open(self.lock_path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                return None
        fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None
        return fd

    def _holder(self) -> str:
        try:
            return self.lock_path.read_text().strip() or "unknown pid"
        except OSError:
            return "unknown pid"

    def _release(self) -> None:
        if self._lock_fd is None:
            return
        try:
            self.lock_path.unlink(missing_ok=True)  # while still held: a waiting run then sees a new file
        finally:
            os.close(self._lock_fd)
            self._lock_fd = None

    # ---------------------------------------------------------------- under the claim
    def _recover(self) -> None:
        """Finish or undo a replace that a killed run left half done (see the module docstring)."""
        name, parent = self.path.name, self.path.parent
        olds = sorted(_siblings(self.path, f".{name}.old-"), key=lambda p: p.stat().st_mtime, reverse=True)
        legacy = parent / f".{name}.old"  # left by HeliMan-Gym 0.2.0, which did not record the new folder
        if legacy.is_dir():
            olds.append(legacy)
        for old in olds:
            current = _identity(self.path)
            tag = old.name[len(f".{name}.old-"):].split("-")
            new_id = (int(tag[0]), int(tag[1])) if old is not legacy and len(tag) == 2 and all(
                t.isdigit() for t in tag) else None
            if current is None:
                os.rename(old, self.path)
                _warn(f"restored {self.path} from {old.name}: an earlier run was stopped while replacing it")
            elif new_id is not None and current == new_id:
                shutil.rmtree(old, ignore_errors=True)
            else:
                _warn(f"{old} holds an earlier folder of {self.path} that an interrupted run left; it is kept: "
                      "remove it yourself once you have checked it")

    def _check(self) -> None:
        p = self.path
        if p.exists() and not p.is_dir():
            raise OutputExistsError(errno.EEXIST, f"output folder {str(self.requested)!r} is an existing file: "
                                                  "choose another --out", str(p))
        if p.is_dir() and any(p.iterdir()) and not self.force:
            raise OutputExistsError(errno.EEXIST, f"output folder {str(self.requested)!r} exists and is not empty: "
                                                  "use --force to overwrite it or choose another --out", str(p))

    def _clean_stale(self) -> None:
        """Remove staging folders of this output folder whose owner (a run on this host) is gone."""
        prefix = f".{self.path.name}.staging-"
        for st in _siblings(self.path, prefix):
            host, _, rest = st.name[len(prefix):].rpartition("-")[0].rpartition("-")
            pid = rest if rest.isdigit() else ""
            if st.is_dir() and host == _host() and pid and not _alive(int(pid)):
                shutil.rmtree(st, ignore_errors=True)

    def __enter__(self) -> Path:
        self._claim()
        try:
            self._recover()
            self._clean_stale()
            self._check()
            for _ in range(100):
                staging = self.path.with_name(f".{self.path.name}.staging-{_host()}-{os.getpid()}-"
                                              f"{secrets.token_hex(4)}")
                try:
                    staging.mkdir()
                    break
                except FileExistsError:
                    continue
            self.staging = staging
        except BaseException as exc:
            self._release()
            if isinstance(exc, OSError) and not isinstance(exc, OutputError):
                raise _output_error(exc, self.path) from exc
            raise
        return staging

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        try:
            if exc_type is not None:
                shutil.rmtree(self.staging, ignore_errors=True)
                if isinstance(exc, OSError) and not isinstance(exc, OutputError) and exc.filename is not None \
                        and str(exc.filename).startswith(str(self.staging)):
                    raise _output_error(exc, self.path) from exc  # writing the outputs failed (a full disk, ...)
                return
            try:
                self._publish()
            except OSError as err:
                if isinstance(err, OutputError):
                    raise
                raise _output_error(err, self.path) from err
        finally:
            self._release()

    def _publish(self) -> None:
        assert self.staging is not None
        p = self.path
        claimed = self._identity_at_claim
        if _identity(p) != claimed:
            self._set_aside("was created or replaced by someone else while this run was writing")
        if claimed is not None and self._snapshot_at_claim:  # a non-empty folder, replaced only with force
            if not self.force or snapshot(p) != self._snapshot_at_claim:
                self._set_aside("was changed by someone else while this run was writing")
            self._replace()
            return
        try:
            os.rename(self.staging, p)  # onto nothing, or onto the empty folder that was there
        except OSError as exc:
            if exc.errno in (errno.EEXIST, errno.ENOTEMPTY):
                self._set_aside("was filled by someone else while this run was writing")
            raise

    def _replace(self) -> None:
        """Put the staging folder in place of OUT (force): OUT set aside as `.OUT.old-DEV-INO` and checked
        again there, the staging folder renamed to OUT, then the entries OUT held when it was noted removed."""
        assert self.staging is not None
        p = self.path
        st = os.stat(self.staging)
        old = p.with_name(f".{p.name}.old-{st.st_dev}-{st.st_ino}")
        os.rename(p, old)  # from here on nothing reaches the old folder by the path OUT
        if _identity(old) != self._identity_at_claim or snapshot(old) != self._snapshot_at_claim:
            try:  # changed in the instant between the check and the rename: give it back
                os.rename(old, p)
            except OSError:
                _warn(f"{old} holds {p} as someone left it; it is kept: move it back yourself")
            self._set_aside("was changed by someone else while this run was writing")
        try:
            os.rename(self.staging, p)
        except OSError as exc:
            if exc.errno in (errno.EEXIST, errno.ENOTEMPTY):
                _warn(f"{old} holds the folder this run was to replace; it is kept")
                self._set_aside("was created by someone else while this run was replacing it")
            raise
        remove_noted(old, self._snapshot_at_claim)

    def _set_aside(self, why: str) -> None:
        """Leave the output folder alone: move the run's outputs to OUT.new-TOKEN and say so."""
        assert self.staging is not None
        aside = self.path.with_name(f"{self.path.name}.new-{secrets.token_hex(4)}")
        os.rename(self.staging, aside)
        raise OutputExistsError(errno.EEXIST, f"output folder {str(self.path)!r} {why}: it is left untouched; this "
                                              f"run's outputs are in {aside}", str(self.path))


def remove_noted(folder: Path, noted: frozenset[Entry]) -> None:
    """Remove from `folder` the entries of its snapshot `noted` (each only if it is still the same entry),
    then the folder if nothing else is left; anything else in it is kept, with a warning."""
    kept = 0
    for entry in sorted(noted, key=lambda e: e[0].count("/"), reverse=True):  # the deepest first
        rel, kind = entry[0], entry[1]
        path = folder / rel
        try:
            st = os.lstat(path)
            same = (rel, stat.S_IFMT(st.st_mode), st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns,
                    st.st_ctime_ns) == entry
            if kind == stat.S_IFDIR:
                if (st.st_dev, st.st_ino) == (entry[2], entry[3]):
                    os.rmdir(path)  # only once empty: what was added below it stays
                else:
                    kept += 1
            elif same:
                os.unlink(path)
            else:
                kept += 1
        except FileNotFoundError:
            continue
        except OSError:
            kept += 1
    try:
        os.rmdir(folder)
    except FileNotFoundError:
        return
    except OSError:
        kept += 1
    if kept:  # out of the recovery's way (it removes a `.OUT.old-` folder whose replace had finished)
        final = folder.with_name(f"{out_name(folder)}.kept-{secrets.token_hex(4)}")
        try:
            os.rename(folder, final)
        except OSError:
            final = folder
        _warn(f"{final}: entries written into the replaced folder after this run checked it are kept there: "
              "move them yourself")


def out_name(old: Path) -> str:
    """OUT of a `.OUT.old-DEV-INO` folder."""
    return old.name[1:].rsplit(".old-", 1)[0]


class ClaimedFolder(RunFolder):
    """A folder that a run writes in place rather than publishing it at the end (train.py: its checkpoints are
    resumed from), claimed with RunFolder's lock file for the whole run: `with ClaimedFolder(out):` raises
    OutputExistsError while another live run holds `out`; the lock frees itself when its process dies."""

    def __init__(self, path: str | Path) -> None:
        self.requested = Path(path)
        self.path = resolve_output_folder(path)
        self.force = False
        self._lock_fd = None
        self.staging = None

    def __enter__(self) -> Path:
        self._claim()
        return self.path

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        self._release()
