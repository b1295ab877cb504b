"""Outputs written atomically: into a temporary file beside the target, then renamed over it
(``os.replace``), so a failed or interrupted write never leaves a partial file nor clobbers the
file that was there. A write that fails raises :class:`truck_env.errors.ArgumentError` naming
the argument and the path."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from truck_env.errors import ArgumentError, check_output_file

__all__ = ["atomic_output"]


@contextlib.contextmanager
def atomic_output(name: str, path: str | Path) -> Iterator[Path]:
    """Yield a temporary path in ``path``'s directory (same suffix); on a clean exit it replaces
    ``path``, on an error it is removed and ``path`` is untouched. ``path`` is checked first
    (:func:`truck_env.errors.check_output_file`); an ``OSError`` of the write or the rename is
    an :class:`ArgumentError` about ``name``."""
    target = check_output_file(name, path)
    tmp: Path | None = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=f".tmp{target.suffix}")
        os.close(fd)
        tmp = Path(tmp_name)
        # mkstemp makes the file private (0600): give it the mode the target has, or 0644
        os.chmod(tmp, target.stat().st_mode & 0o777 if target.exists() else 0o644)
        yield tmp
        os.replace(tmp, target)
    except OSError as e:
        raise ArgumentError(name, str(path), f"a file that can be written ({e.strerror or e})") from None
    finally:
        if tmp is not None:
            tmp.unlink(missing_ok=True)
