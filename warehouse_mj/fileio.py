"""Files in and out: atomic output, and JSON input whose failures are one-line errors.

An interrupted command leaves either the old file or the new one, never half of one.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, BinaryIO

from warehouse_mj.errors import UserError, one_line


def _default_mode() -> int:
    """The permissions a plain open() would give a new file under the current umask."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


@contextmanager
def open_atomic(path: Path) -> Iterator[BinaryIO]:
    """A binary handle on a temporary file beside ``path`` that becomes ``path`` when the block ends.

    For output too large to hold in memory as one ``bytes`` (a replay buffer of a gigabyte):
    the caller streams into the handle; on a clean exit the file is flushed, fsynced and renamed
    over ``path``; on any exception (or a kill) the temporary file is removed, or left as an
    ignorable ``.<name>.*.tmp``, and ``path`` is untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, _default_mode())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextmanager
def staged_folder(out: Path) -> Iterator[Path]:
    """A path to build the new folder ``out`` at, beside it; renamed to ``out`` when the block ends without error.

    The caller creates the folder at the yielded path and fills it; an interrupted or failed
    block leaves nothing at ``out`` and no staging behind. An empty folder already at ``out``
    is replaced; the caller refuses any other.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        target = staging / out.name
        yield target
        if out.is_dir():
            out.rmdir()
        os.replace(target, out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    with open_atomic(path) as handle:
        handle.write(data)


def write_text_atomic(path: Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def read_json(path: Path, what: str) -> Any:
    """A JSON file's content; one-line UserError naming ``what`` when it is missing or unreadable."""
    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise UserError(f"no {what} at {path}") from None
    except (OSError, ValueError) as exc:
        raise UserError(f"{path} is not a readable {what}: {one_line(exc, 120)}") from None


def check_output_dir(path: Path, option: str = "--out") -> None:
    """One-line UserError unless ``path`` is a folder or one can be made there; creates nothing lasting.

    Checked before any work starts, so an output path under a file, or under a folder this user
    cannot write, costs the user one line and exit 2 instead of a crash at the end of a long run.
    ``option`` names the flag in the message ("" when argparse names it itself).
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UserError(f"{_named(option, path)} exists and is not a folder")
    _check_creatable(path, _named(option, path))


def check_output_file(path: Path, option: str = "--out") -> None:
    """One-line UserError unless a file can be written at ``path`` (its folder exists or can be made)."""
    path = Path(path)
    if path.is_dir():
        raise UserError(f"{_named(option, path)} is a folder; give a file name")
    _check_creatable(path.parent if str(path.parent) else Path("."), _named(option, path))


def _named(option: str, path: Path) -> str:
    return f"{option} {path}" if option else str(path)


def _check_creatable(folder: Path, subject: str) -> None:
    """The nearest existing ancestor of ``folder`` (itself, if it exists) must be a folder a file can be made in.

    Probed with a temporary file that is gone at once: permission bits do not tell for root,
    read-only mounts or /proc, a real attempt does.
    """
    ancestor = folder.absolute()
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise UserError(f"cannot write {subject}: {ancestor} is not a folder")
    try:
        with tempfile.TemporaryFile(dir=ancestor):
            pass
    except OSError as exc:
        raise UserError(f"cannot write {subject}: {ancestor}: {exc.strerror or one_line(exc)}") from None


def check_markdown_path(path: Path, option: str = "--out") -> None:
    """One-line UserError unless ``path`` names a .md file (a report's .json goes beside it)."""
    if Path(path).suffix != ".md":
        raise UserError(f"{option} {path}: give a .md file (the .json goes beside it)")


def write_markdown_with_json(path: Path, text: str, document: Any) -> None:
    """A report as Markdown at ``path`` and its figures as ``path`` with .json, each written atomically.

    The JSON goes first: a reader who finds the table also finds the figures behind it.
    """
    check_markdown_path(path)
    write_text_atomic(Path(path).with_suffix(".json"), json.dumps(document, indent=1) + "\n")
    write_text_atomic(path, text)


def run_report_tool(out: Path, build: Callable[[], tuple[str, Any]]) -> int:
    """A report tool's body: ``build()`` gives (Markdown, figures), written to ``out`` and ``out``.json.

    The tools' shared exit contract: a bad input (``UserError``) or an unwritable ``out`` is one line
    on stderr and exit 2, nothing written; otherwise the table is printed and the exit is 0.
    """
    try:
        check_markdown_path(out)
        check_output_file(out)
        text, document = build()
        write_markdown_with_json(out, text, document)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"error: cannot write {out}: {exc.strerror or one_line(exc)}", file=sys.stderr)
        return 2
    print(text, end="")
    return 0
