"""Named preset files (YAML) and the one rule that turns "a preset name or a YAML path" into settings.

Near-miss operator presets, domain-randomization presets and environment configs are all given
the same way, on the command line or in a config: a shipped preset's name, or a path to a YAML
file of one's own. One loader reads all of them, so they resolve and fail alike:

1. A shipped preset's name (a ``*.yaml`` stem in the kind's folder) means that preset. A name
   wins over a file of the same name in the working folder: write ``./default`` to mean the file.
2. Anything else is a path, accepted when it is a file.
3. Otherwise: a text with a folder part or a ``.yaml``/``.yml`` suffix is a missing file
   ("cannot read ..."); a bare word is an unknown preset, and the error lists the shipped ones.

The file must be UTF-8 YAML whose top level is a mapping; an empty file (or one of comments
only) is an empty mapping, and the kind's own ``from_dict`` decides what an empty mapping means.
Every error is one line. What the keys mean is not the loader's business: it returns the
mapping with the preset's name (or the file's stem) and the source that errors should name.

A kind is a label for messages and the folder its shipped presets live in. The kinds of this
package are below; a kind kept elsewhere (the training presets in the top-level
``training/presets/`` folder) is made the same way: ``PresetKind("training", that_folder)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

from warehouse_mj.errors import UserError, one_line

SHIPPED_DIR = Path(__file__).resolve().parent
_YAML_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class PresetKind:
    """What a preset is for (``label``, as messages say it) and where its shipped files are.

    ``folder`` None: nothing is shipped, every name is a path.
    """

    label: str
    folder: Path | None

    def names(self) -> tuple[str, ...]:
        """The shipped presets' names, sorted."""
        if self.folder is None:
            return ()
        return tuple(sorted(path.stem for path in self.folder.glob("*.yaml")))

    def shipped_path(self, name: str) -> Path | None:
        """The file of a shipped preset, or None when ``name`` is not one."""
        return self.folder / f"{name}.yaml" if name in self.names() and self.folder is not None else None


NEAR_MISS = PresetKind("near-miss", SHIPPED_DIR / "nearmiss")
RANDOMIZATION = PresetKind("randomization", SHIPPED_DIR / "randomization")
ENVIRONMENT = PresetKind("environment", None)  # environment configs: users' files only, for now


class LoadedPreset(NamedTuple):
    """A preset file read and parsed: its name, its top-level mapping and the source to name in errors."""

    name: str  # the shipped preset's name, or the file's stem
    values: dict[str, Any]
    source: str  # the file's path, as errors about its values should say it


def load_preset(kind: PresetKind, name_or_path: str | Path) -> LoadedPreset:
    """Resolve a preset name or YAML path by the module's rule and return its parsed mapping."""
    text = str(name_or_path)
    path = kind.shipped_path(text)
    if path is None:
        path = Path(text)
        if not path.is_file() and not _looks_like_path(text):
            raise UserError(_unknown(kind, text))
    return LoadedPreset(path.stem, read_yaml_mapping(path, kind.label), str(path))


def read_yaml_mapping(path: Path, label: str) -> dict[str, Any]:
    """The top-level mapping of a UTF-8 YAML file; one-line UserError when it cannot be read or is not one."""
    import yaml  # here, not at the top: the command line lists preset names in --help without it

    try:
        content = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise UserError(f"cannot read {label} file {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise UserError(f"{label} file {path} is not UTF-8 text") from None
    try:
        data = yaml.safe_load(content)
    except yaml.YAMLError as exc:
        raise UserError(f"{label} file {path} is not valid YAML: {_yaml_problem(exc)}") from None
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise UserError(f"{path}: expected a mapping of {label} settings at the top level, got {type(data).__name__}")
    return dict(data)


def _looks_like_path(text: str) -> bool:
    return "/" in text or "\\" in text or text.endswith(_YAML_SUFFIXES)


def _unknown(kind: PresetKind, text: str) -> str:
    names = kind.names()
    shipped = f"choose one of {', '.join(names)} or give" if names else "give"
    return f"unknown {kind.label} preset {one_line(repr(text), 80)}; {shipped} a path to a YAML file"


def _yaml_problem(exc: Exception) -> str:
    """What PyYAML found wrong, with where, on one line (its own message is a paragraph)."""
    first_line = next(iter(str(exc).strip().splitlines()), "")
    problem = getattr(exc, "problem", None) or first_line or type(exc).__name__
    mark = getattr(exc, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return one_line(f"{problem}{where}", 160)


__all__ = [
    "ENVIRONMENT",
    "NEAR_MISS",
    "RANDOMIZATION",
    "SHIPPED_DIR",
    "LoadedPreset",
    "PresetKind",
    "load_preset",
    "read_yaml_mapping",
]
