"""The files of one run, never half-written under their final names (issue 14,
docs/decisions.md "Nothing half-written").

A run writes into a fresh temporary directory inside its output directory (the same
file system, so a rename is atomic) and moves each file under its final name only when
the run is complete (commit). A run that fails leaves the output directory as it was
(discard); a run stopped by a signal keeps what it did, in OUT/interrupted/ with a
summary.json whose status says so (keep_interrupted). A run killed outright (SIGKILL,
power loss) leaves only a hidden .osampc-partial-* directory behind.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

PARTIAL_PREFIX = ".osampc-partial-"
INTERRUPTED_DIR = "interrupted"


class RunOutputs:
    """with RunOutputs(out_dir) as outputs: write outputs.path(name)...; outputs.commit().
    Leaving the block without commit() or keep_interrupted() discards the files."""

    def __init__(self, out_dir: Path):
        self.out_dir = Path(out_dir)
        self.tmp = Path(tempfile.mkdtemp(prefix=PARTIAL_PREFIX, dir=self.out_dir))
        umask = os.umask(0)
        os.umask(umask)
        self.tmp.chmod(0o777 & ~umask)  # mkdtemp's 0700, as a plain mkdir would have made it
        self._done = False

    def path(self, name: str) -> Path:
        """Where to write file name now (in the temporary directory)."""
        return self.tmp / name

    def final(self, name: str) -> Path:
        """Where file name ends up after commit()."""
        return self.out_dir / name

    @property
    def interrupted_dir(self) -> Path:
        return self.out_dir / INTERRUPTED_DIR

    def commit(self, last: tuple[str, ...] = ()) -> None:
        """Every file and directory written under its final name, those named in last at
        the end in that order (the summary: a summary.json next to a timeseries.csv means
        the CSV is whole). A directory (reproduce's runs/)
        replaces the previous one whole: the old one is moved aside first (two renames,
        not one atomic step), then deleted."""
        names = sorted(p.name for p in self.tmp.iterdir() if p.name not in last)
        aside = self.tmp / ".previous"
        aside.mkdir()
        for name in [*names, *last]:
            new, final = self.tmp / name, self.out_dir / name
            if new.is_dir() and final.is_dir():
                os.replace(final, aside / name)
            os.replace(new, final)
        shutil.rmtree(self.tmp)
        self._done = True

    def clear_interrupted(self) -> None:
        """Deletes the OUT/interrupted/ of an earlier run (after a complete one)."""
        shutil.rmtree(self.interrupted_dir, ignore_errors=True)

    def keep_interrupted(self) -> Path:
        """The temporary directory becomes OUT/interrupted/ (replacing an older one); the
        files under the final names stay those of the last complete run."""
        shutil.rmtree(self.interrupted_dir, ignore_errors=True)
        os.replace(self.tmp, self.interrupted_dir)
        self._done = True
        return self.interrupted_dir

    def discard(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)
        self._done = True

    def __enter__(self) -> "RunOutputs":
        return self

    def __exit__(self, *exc) -> None:
        if not self._done:
            self.discard()


def write_atomic(path: Path, data: bytes) -> None:
    """data to path through a temporary file in the same directory, then a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
