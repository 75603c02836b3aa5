"""Ship a trained policy: its ONNX export, its checkpoint and a model card in ``training/policies/<name>/``.

A shipped policy is what a user evaluates, renders or deploys without training: the folder holds

  - ``policy.onnx``: the deterministic actor, what ``warehouse-mj eval --policy`` and
    ``warehouse_mj.deploy.PolicyRunner`` take (exported from the checkpoint with
    ``warehouse_mj_train.export.export_onnx``; a DDPG run's own ``policy.onnx``, copied, since a
    DDPG checkpoint exports only inside its trainer);
  - ``checkpoint.pt`` (a DDPG run: ``checkpoint.zip``, SB3's format): the checkpoint as the run
    wrote it, byte for byte, optimiser state included, so a user can fine-tune from it;
  - ``settings.json``: the run's resolved settings, everything the run depended on;
  - ``student.pt``, for a run that began with a distillation stage: its student before PPO, so
    that another fine-tuning (an ablation, another lambda) can start from the same student
    (``cp student.pt RUN/`` before ``warehouse-mj train --out RUN``). Distilling again on another
    machine gives another student: torch rounds differently there (results/issue23);
  - ``model_card.md``: what it is, how it was trained, its observation and action contract, its
    evaluation and how to run it; ``card.json``: the same facts and the files' sha256 and sizes.

The facts are read, not typed in: the preset, seed and budget from the run's ``settings.json``,
iterations, env steps, wall time and env-steps/s from its ``progress.jsonl`` (up to the shipped
checkpoint), the contract from the export's deploy metadata, the evaluation from ``eval``'s
``summary.json`` files. The folder is written atomically: staged beside it, then swapped in, so
rerunning the tool over a shipped policy (the lead engineer re-ships the final ones) replaces it
whole or not at all. Bad input is one ``error: ...`` line and exit code 2.

    .venv/bin/python tools/ship_policy.py RUN_DIR --checkpoint model_849.pt --name near_miss
        [--eval-summary runs/eval/summary.json ...] [--note TEXT] [--policies-dir training/policies]

A shipped policy's evaluation can be measured again without its run folder (runs stay out of
git): ``--recard training/policies/near_miss --eval-summary ...`` rewrites its card's evaluation
(and ``--note``, when given) and leaves every shipped file and its sha256 as they are; ``--recard``
alone writes model_card.md again from card.json, in this tool's current layout.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import re
import shutil
import statistics
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from warehouse_mj.errors import UserError
from warehouse_mj.fileio import read_json, write_text_atomic

ROOT = Path(__file__).resolve().parent.parent
POLICIES_DIR = ROOT / "training" / "policies"
ONNX_NAME = "policy.onnx"
CARD_MD = "model_card.md"
CARD_JSON = "card.json"
SETTINGS_NAME = "settings.json"
CARD_FORMAT = "warehouse-mj-model-card"
CARD_VERSION = 1
# A folder name that is safe on every file system and in a shell command: no dots, no slashes.
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$")
_DDPG_MODEL = re.compile(r"^model_(\d+)\.zip$")


# ----- reading the run --------------------------------------------------------------------------
def progress_lines(run_dir: Path) -> list[dict]:
    """The run's progress.jsonl lines (whole lines only: a killed run may have torn its last one)."""
    from warehouse_mj_train.runlog import PROGRESS_FILE, read_progress

    return read_progress(run_dir / PROGRESS_FILE)


def budget_facts(lines: Sequence[Mapping[str, Any]], upto: Mapping[str, Any] | None) -> dict[str, Any]:
    """Env steps, wall minutes and the median env-steps/s of the progress lines up to ``upto`` (a line).

    None for each figure the log does not give (a run without progress.jsonl, or a checkpoint
    whose line is missing). The median, not the mean: one slow iteration (a checkpoint, a busy
    machine) does not move it.
    """
    if upto is None:
        return {"env_steps": None, "minutes": None, "median_env_steps_per_s": None}
    rates = [
        float(r)
        for line in lines
        if line.get("env_steps", 0) <= upto["env_steps"]
        and isinstance(r := line.get("perf/env_steps_per_s"), int | float)
        and math.isfinite(r)
    ]
    return {
        "env_steps": int(upto["env_steps"]),
        "minutes": float(upto["minutes"]),
        "median_env_steps_per_s": round(statistics.median(rates), 1) if rates else None,
    }


def ppo_facts(run_dir: Path, checkpoint: Path, settings: Mapping[str, Any]) -> dict[str, Any]:
    """What a PPO checkpoint holds: iterations done and the budget it took; UserError if it is not this run's."""
    from warehouse_mj_train import settings as run_settings
    from warehouse_mj_train.checkpoint import read_checkpoint

    loaded, meta = read_checkpoint(checkpoint)
    recorded = meta.get("extra", {}).get("settings_fingerprint")
    if recorded is not None and recorded != run_settings.fingerprint(settings):
        raise UserError(f"{checkpoint} was written by a run with other settings than {run_dir / SETTINGS_NAME}")
    iterations = int(loaded["iter"]) + 1  # model_<i>.pt is saved after iteration i (0-based) is done
    lines = progress_lines(run_dir)
    line = next((r for r in lines if r.get("iteration") == iterations), None)
    return {"iterations": iterations, **budget_facts(lines, line)}


def ddpg_facts(run_dir: Path, checkpoint: Path, settings: Mapping[str, Any]) -> dict[str, Any]:
    """What a DDPG checkpoint holds (its ``checkpoint_<steps>.json``): env and gradient steps, minutes."""
    from warehouse_mj_train import settings as run_settings

    match = _DDPG_MODEL.match(checkpoint.name)
    if match is None:
        raise UserError(f"{checkpoint}: a DDPG run's checkpoints are model_<env_steps>.zip")
    state = read_json(run_dir / f"checkpoint_{match.group(1)}.json", "DDPG checkpoint state")
    if not isinstance(state, dict) or state.get("model") != checkpoint.name:
        raise UserError(f"{run_dir}: checkpoint_{match.group(1)}.json does not describe {checkpoint.name}")
    if state.get("settings_fingerprint") != run_settings.fingerprint(settings):
        raise UserError(f"{checkpoint} was written by a run with other settings than {run_dir / SETTINGS_NAME}")
    lines = [r for r in progress_lines(run_dir) if r.get("env_steps", 0) <= state["env_steps"]]
    facts = budget_facts(lines, lines[-1] if lines else None)
    facts.update(env_steps=int(state["env_steps"]), minutes=round(float(state["elapsed_s"]) / 60.0, 3))
    return {"iterations": None, "gradient_steps": int(state["gradient_steps"]), **facts}


def distill_facts(run_dir: Path, settings: Mapping[str, Any]) -> dict[str, Any] | None:
    """The distillation stage a student run began with (its ``distill.json``), or None for a run without one.

    The stage's env steps are its samples (one per environment and control step, the teacher's
    round included) and its minutes the wall time to the end of its last round. ``progress.jsonl``
    counts env steps from the first PPO iteration, and minutes with the stage's included.
    """
    if "distill" not in settings:
        return None
    from warehouse_mj_train.distill import LOG_FILE, DistillConfig

    teacher = DistillConfig.from_dict(settings["distill"], str(run_dir / SETTINGS_NAME)).teacher
    path = run_dir / LOG_FILE
    rounds = read_json(path, "the distillation stage's log (distill.json)")
    needed = {"round", "driver", "samples", "minutes", "success", "collision", "loss"}
    if not (isinstance(rounds, list) and rounds and all(isinstance(r, dict) and needed <= set(r) for r in rounds)):
        raise UserError(f"{path} is not a distillation log (one record per DAgger round, made by warehouse-mj train)")
    last = rounds[-1]
    return {
        "teacher": teacher,
        "dagger_rounds": len(rounds) - 1,  # after the round the teacher drives
        "env_steps": int(last["samples"]),
        "minutes": round(float(last["minutes"]), 3),  # as progress.jsonl rounds its minutes
        "last_round": {"success": last["success"], "collision": last["collision"], "loss": last["loss"]},
    }


def training_command(settings: Mapping[str, Any], run_dir: Path, shipped_preset: bool) -> str:
    """The ``warehouse-mj train`` command that makes this run (its every override spelled out)."""
    preset = settings["preset"] if shipped_preset else f"{settings['preset']}.yaml"
    env = settings["env"]
    parts = [
        "warehouse-mj train",
        f"--preset {preset}",
        f"--randomization {env['randomization']}",
        f"--people {env['people_behaviour']}",
        f"--envs {settings['envs']}",
        f"--seed {settings['seed']}",
    ]
    if settings.get("algorithm", "ppo") != "ppo":
        parts.append(f"--minutes {settings['minutes']:g}")
    else:
        parts.append(f"--iterations {settings['iterations']}")
    parts.append(f"--out {run_dir.as_posix()}")
    return " ".join(parts)


def commit_of(
    settings: Mapping[str, Any], run_commit: str | None = None, run_dir: Path | None = None
) -> dict[str, Any]:
    """The commit the run started on, else this checkout's, labelled the shipping commit.

    ``run_commit`` (what the run's launcher logged) comes first; then the first stretch in the
    run's ``run_info.json`` (runs record it since stop 11; later stretches' commits, where they
    differ, are listed as ``resumed_on``); then a ``commit`` in settings.json.
    """
    from warehouse_mj_train.runlog import read_run_info, source_commit

    recorded = run_commit or settings.get("commit")
    if not run_commit and run_dir is not None:
        shas = [s.get("sha") for s in read_run_info(run_dir)["stretches"] if isinstance(s, dict)]
        shas = [sha for sha in shas if isinstance(sha, str) and sha]
        if shas:
            later = sorted({sha[:7] for sha in shas[1:]} - {shas[0][:7]})
            return {"sha": shas[0][:7], "kind": "run", **({"resumed_on": later} if later else {})}
    if isinstance(recorded, str) and recorded:
        if not all(c in "0123456789abcdef" for c in recorded.lower()) or not 7 <= len(recorded) <= 40:
            raise UserError(f"--run-commit {recorded!r}: not a git commit id (7 to 40 hex digits)")
        return {"sha": recorded, "kind": "run"}
    here = source_commit()  # the one git probe, shared with the trainers' run_info.json
    return {"sha": (here["sha"] or "unknown")[:7], "kind": "shipping", "dirty": here["dirty"]}


# ----- the evaluation ---------------------------------------------------------------------------
_ROW_KEYS = (
    "policy",
    "randomization",
    "people",
    "density",
    "episodes",
    "success_rate",
    "success_rate_ci",
    "collision_rate",
    "collision_rate_ci",
    "near_misses_per_episode",
    "near_misses_per_episode_ci",
)


def evaluation_rows(paths: Sequence[Path]) -> list[dict[str, Any]]:
    """The headline figures of every row of the given ``eval`` summary.json files, with where they came from.

    The seeds and layout preset come from the episodes.jsonl beside a summary when it is there
    (summary.json itself does not record them).
    """
    rows = []
    for path in paths:
        summary = read_json(path, "evaluation summary.json")
        found = summary.get("rows") if isinstance(summary, dict) else None
        if not isinstance(found, list) or not found:
            raise UserError(f"{path} is not an evaluation summary: no 'rows' (made by warehouse-mj eval)")
        seeds, layouts = _episode_set_of(path.parent)
        for row in found:
            missing = [k for k in _ROW_KEYS if not isinstance(row, dict) or k not in row]
            if missing:
                raise UserError(f"{path}: a row lacks {', '.join(missing)}")
            rows.append(
                {
                    **{k: row[k] for k in _ROW_KEYS},
                    "source": str(path),
                    "seeds": seeds.get(row["policy"]),
                    "layout_preset": layouts.get(row["policy"]),
                }
            )
    return rows


def _episode_set_of(folder: Path) -> tuple[dict[str, list[int]], dict[str, str]]:
    """Per policy name: the evaluation seeds and layout preset of the episodes.jsonl in ``folder`` ({} without it)."""
    seeds: dict[str, set[int]] = {}
    layouts: dict[str, str] = {}
    try:
        text = (folder / "episodes.jsonl").read_text()
    except OSError:
        return {}, {}
    for line in text.splitlines():
        try:
            record = json.loads(line)
        except ValueError:
            continue
        policy = record.get("policy")
        if isinstance(record.get("seed"), int):
            seeds.setdefault(policy, set()).add(record["seed"])
        if isinstance(record.get("layout_preset"), str):
            layouts.setdefault(policy, record["layout_preset"])
    return {k: sorted(v) for k, v in seeds.items()}, layouts


# ----- writing the folder -----------------------------------------------------------------------
def file_facts(path: Path) -> dict[str, Any]:
    """sha256 and size of a file: what card.json promises the folder holds."""
    return {"sha256": hashlib.sha256(path.read_bytes()).hexdigest(), "bytes": path.stat().st_size}


def _default_dir_mode() -> int:
    """The permissions a plain mkdir would give a folder under the current umask."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o777 & ~umask


def replace_folder(staged: Path, target: Path) -> None:
    """Put the staged folder at ``target``: renames only, the old folder set aside first and removed last."""
    old = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent))
        old.rmdir()
        target.rename(old)
    try:
        staged.rename(target)
    except OSError:
        if old is not None:
            old.rename(target)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def ship(
    run_dir: Path,
    checkpoint_name: str,
    name: str,
    eval_summaries: Sequence[Path] = (),
    note: str | None = None,
    policies_dir: Path = POLICIES_DIR,
    run_commit: str | None = None,
) -> Path:
    """Write ``policies_dir/name`` (see the module docstring); return it. Every bad input is a UserError."""
    from warehouse_mj.deploy import PolicyRunner
    from warehouse_mj_train import settings as run_settings
    from warehouse_mj_train.distill import STUDENT_FILE
    from warehouse_mj_train.presets import TRAINING

    if not _NAME.match(name):
        raise UserError(f"--name {name!r}: use letters, digits, '_' and '-' (at most 64), a letter or digit first")
    if not run_dir.is_dir():
        raise UserError(f"no training run at {run_dir}")
    if run_commit is not None:
        commit_of({}, run_commit)  # refuse a bad id before anything is staged
    settings = read_json(run_dir / SETTINGS_NAME, "training run settings (settings.json)")
    if not isinstance(settings, dict) or not {"preset", "env", "seed", "envs"} <= set(settings):
        raise UserError(f"{run_dir / SETTINGS_NAME} is not a training run's settings (made by warehouse-mj train)")
    checkpoint = run_dir / checkpoint_name
    if not checkpoint.is_file():
        raise UserError(f"no checkpoint {checkpoint_name} in {run_dir}")
    algorithm = settings.get("algorithm", "ppo")
    ddpg = algorithm != "ppo"  # SB3's DDPG, TD3 or SAC: one checkpoint layout
    facts = ddpg_facts(run_dir, checkpoint, settings) if ddpg else ppo_facts(run_dir, checkpoint, settings)
    evaluation = evaluation_rows(eval_summaries)
    shipped_preset = settings["preset"] in TRAINING.names()

    policies_dir.mkdir(parents=True, exist_ok=True)
    staged = Path(tempfile.mkdtemp(prefix=f".{name}.", suffix=".tmp", dir=policies_dir))
    try:
        staged.chmod(_default_dir_mode())  # mkdtemp's 0700 would make the shipped folder private
        checkpoint_file = "checkpoint.zip" if ddpg else "checkpoint.pt"
        shutil.copyfile(checkpoint, staged / checkpoint_file)
        shipped_files = [ONNX_NAME, checkpoint_file, SETTINGS_NAME]
        if "distill" in settings and (run_dir / STUDENT_FILE).is_file():  # the distilled actor before PPO
            shutil.copyfile(run_dir / STUDENT_FILE, staged / STUDENT_FILE)
            shipped_files.append(STUDENT_FILE)
        if ddpg:
            _copy_ddpg_export(run_dir, checkpoint, staged / ONNX_NAME)
        else:
            from warehouse_mj_train.export import export_onnx

            export_onnx(checkpoint, staged / ONNX_NAME)  # from the run's file: its metadata names model_<i>.pt
        write_text_atomic(staged / SETTINGS_NAME, json.dumps(settings, indent=1, sort_keys=True) + "\n")
        runner = PolicyRunner.from_file(staged / ONNX_NAME)  # the deploy side must open what is shipped
        env = run_settings.env_config(settings)
        card = {
            "format": CARD_FORMAT,
            "version": CARD_VERSION,
            "name": name,
            "algorithm": algorithm,
            "preset": settings["preset"],
            "preset_shipped": shipped_preset,
            "preset_description": settings.get("description") or _preset_description(settings["preset"]),
            "run": run_dir.name,
            "checkpoint": checkpoint.name,
            "training": {
                "command": training_command(settings, run_dir, shipped_preset),
                "seed": settings["seed"],
                "envs": settings["envs"],
                "rollout_steps": settings.get("rollout_steps"),
                "budget": settings.get("minutes" if ddpg else "iterations"),
                "budget_unit": "minutes" if ddpg else "iterations",
                **facts,
                "distillation": None if ddpg else distill_facts(run_dir, settings),
                "env": dict(settings["env"]),
            },
            "commit": commit_of(settings, run_commit, run_dir),
            "contract": {
                "inputs": {k: list(v) for k, v in runner.graph.inputs.items()},
                "output": {"action": [runner.graph.meta["num_actions"]]},
                "control_period_s": 1.0 / env.control_hz,
                "deploy": runner.spec.to_dict(),
            },
            "evaluation": evaluation or None,
            "note": note,
            "files": {f: file_facts(staged / f) for f in shipped_files},
        }
        target = policies_dir / name
        write_text_atomic(staged / CARD_JSON, json.dumps(card, indent=1) + "\n")
        write_text_atomic(staged / CARD_MD, model_card_markdown(card, _display_path(target)))
        replace_folder(staged, target)
    except BaseException:
        shutil.rmtree(staged, ignore_errors=True)
        raise
    return target


def recard(folder: Path, eval_summaries: Sequence[Path], note: str | None = None) -> Path:
    """Rewrite a shipped policy's card with a new evaluation (and note); the shipped files stay byte for byte.

    The card's file facts are checked first: a folder whose files no longer match its card is
    refused, since the new evaluation would then describe other weights.
    """
    card = read_json(folder / CARD_JSON, "model card (card.json)")
    if not isinstance(card, dict) or card.get("format") != CARD_FORMAT:
        raise UserError(f"{folder / CARD_JSON} is not a warehouse-mj model card")
    for file_name, facts in card.get("files", {}).items():
        if not (folder / file_name).is_file() or file_facts(folder / file_name) != facts:
            raise UserError(f"{folder / file_name} does not match its card: re-ship it from its run instead")
    if eval_summaries:  # else the card's own evaluation, written again
        card["evaluation"] = evaluation_rows(eval_summaries) or None
    if note is not None:
        card["note"] = note
    write_text_atomic(folder / CARD_JSON, json.dumps(card, indent=1) + "\n")
    write_text_atomic(folder / CARD_MD, model_card_markdown(card, _display_path(folder)))
    return folder


def _copy_ddpg_export(run_dir: Path, checkpoint: Path, out: Path) -> None:
    """A DDPG run's policy.onnx, if it was exported from ``checkpoint`` (it is written at the end of training)."""
    from warehouse_mj.deploy import OnnxGraph

    exported = run_dir / ONNX_NAME
    source = OnnxGraph(exported).meta.get("source_checkpoint") if exported.is_file() else None
    if source != checkpoint.name:
        found = f"its {ONNX_NAME} was exported from {source}" if source else f"it has no {ONNX_NAME}"
        raise UserError(
            f"{run_dir}: {found}, not {checkpoint.name}; a DDPG checkpoint is exported by its trainer, "
            "at the end of training: ship the run's last checkpoint"
        )
    shutil.copyfile(exported, out)


def _preset_description(preset: str) -> str | None:
    """A shipped preset's description, for runs whose settings predate the key."""
    from warehouse_mj.presets import load_preset
    from warehouse_mj_train.presets import TRAINING

    if preset not in TRAINING.names():
        return None
    return load_preset(TRAINING, preset).values.get("description")


def _budget_lines(stage: Mapping[str, Any] | None, t: Mapping[str, Any], rate: str) -> list[str]:
    """The card's budget lines: the PPO run's, or a student run's two stages and their total.

    ``progress.jsonl``'s minutes count the stage in (the trainer adds a stage that ran before
    the stretch, or in another run), its env steps the PPO stage alone; ``distill.json`` has the
    stage's own.
    """
    if stage is None:
        return [f"- Budget: {_ppo_budget(t, t['minutes'])}; median {rate} env-steps/s"]
    last = stage["last_round"]
    ppo_minutes = None if t["minutes"] is None else max(0.0, t["minutes"] - stage["minutes"])
    env_steps = None if t["env_steps"] is None else stage["env_steps"] + t["env_steps"]
    return [
        f"- Distillation (stage 1): DAgger from `{stage['teacher']}`, the teacher's round and "
        f"{stage['dagger_rounds']} rounds the student drove, {stage['env_steps']:,} env steps, "
        f"{stage['minutes']:.1f} min; the last round: {_share(last['success'])} success, "
        f"{_share(last['collision'])} collisions on the training layouts, fit loss {last['loss']:.3f}",
        f"- PPO fine-tuning (stage 2): {_ppo_budget(t, ppo_minutes)}; median {rate} env-steps/s",
        f"- Both stages: {_or_unknown(env_steps, '{:,}')} env steps, {_or_unknown(t['minutes'], '{:.1f}')} min",
    ]


def _ppo_budget(t: Mapping[str, Any], minutes: float | None) -> str:
    return (
        f"{t['iterations']:,} iterations of the run's {t['budget']:,}, "
        f"{_or_unknown(t['env_steps'], '{:,}')} env steps, {_or_unknown(minutes, '{:.1f}')} min wall time"
    )


def _share(value: float | None) -> str:
    return "no episode ended" if value is None else f"{100.0 * value:.1f}%"


def _scan_history(stack: int, spacing: int, period_s: float) -> str:
    """What the scan input holds in words: consecutive scans, or scans ``spacing`` control periods apart."""
    if spacing <= 1:
        return f"the last {stack} lidar scans"
    return f"{stack} lidar scans {spacing * period_s:g} s apart (every {spacing} control periods)"


def _last_command_text(fields: Sequence[str]) -> str:
    """The proprioception's last-command and drive-history fields in words, or nothing for a policy without them."""
    from warehouse_mj.observation import ObservationSpec

    last_command, steps = ObservationSpec.proprio_layout(list(fields)) or (False, 0)
    if not last_command:
        return ""
    text = "; then the last command sent, on the same two scales"
    if steps:
        text += f"; then the odometry and last command of the {steps} periods before, oldest first (the drive history)"
    return text


def _display_path(folder: Path) -> str:
    """The folder as the card's commands should name it: relative to the project when inside it."""
    try:
        return str(folder.resolve().relative_to(ROOT))
    except ValueError:
        return str(folder)


# ----- the human card ---------------------------------------------------------------------------
def _pct(value: float, ci: Sequence[float]) -> str:
    return f"{100 * value:.1f} [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]"


def _mean(value: float | None, ci: Sequence[float] | None) -> str:
    return "-" if value is None or ci is None else f"{value:.2f} [{ci[0]:.2f}, {ci[1]:.2f}]"


def _or_unknown(value: Any, fmt: str = "{}") -> str:
    return "not recorded" if value is None else fmt.format(value)


def model_card_markdown(card: Mapping[str, Any], folder: str) -> str:
    """``model_card.md``: the card for a person, every figure from ``card`` (card.json)."""
    t = card["training"]
    deploy = card["contract"]["deploy"]
    scan = deploy["scan"]
    low, high = deploy["action_low"], deploy["action_high"]
    algorithm = "PPO (rsl-rl)" if card["algorithm"] == "ppo" else f"{card['algorithm'].upper()} (Stable-Baselines3)"
    description = card["preset_description"] or "no description recorded"
    preset_note = "" if card["preset_shipped"] else " (a preset file of the run's own, not in training/presets/)"
    env = t["env"]
    seeds = env.get("layout_seeds")
    layouts = f"{env['layout_preset']} layouts {', '.join(map(str, seeds))}" if seeds else env["layout_preset"]
    commit = card["commit"]
    if commit["kind"] == "run":
        commit_line = f"`{commit['sha']}`, the commit the run started on"
        if commit.get("resumed_on"):
            commit_line += f" (resumed on {', '.join(f'`{sha}`' for sha in commit['resumed_on'])})"
    else:
        dirty = " (with uncommitted changes)" if commit.get("dirty") else ""
        commit_line = f"`{commit['sha']}`{dirty}, the shipping commit (the run did not record the one it started on)"
    rate = _or_unknown(t["median_env_steps_per_s"], "{:,.0f}")
    if card["algorithm"] != "ppo":
        budget_lines = [
            f"- Budget: {_or_unknown(t['env_steps'], '{:,}')} env steps and {t['gradient_steps']:,} gradient "
            f"steps in {_or_unknown(t['minutes'], '{:.1f}')} min of the run's {t['budget']:g}-minute budget; "
            f"median {rate} env-steps/s"
        ]
    else:
        budget_lines = _budget_lines(t.get("distillation"), t, rate)
    period = card["contract"]["control_period_s"]
    spacing = int(deploy.get("scan_spacing_steps", 1))  # cards before the field: consecutive scans
    onnx = f"{folder}/{ONNX_NAME}"
    lines = [
        f"# {card['name']}: a shipped {algorithm} policy",
        "",
        f"The deterministic actor of checkpoint `{card['checkpoint']}` of the training run `{card['run']}`, "
        f"trained with the `{card['preset']}` preset{preset_note}: {description}.",
        "",
    ]
    if card.get("note"):
        lines += [card["note"], ""]
    lines += [
        "## Files",
        "",
        "| file | bytes | sha256 |",
        "|---|---|---|",
        *(f"| {f} | {v['bytes']:,} | `{v['sha256']}` |" for f, v in card["files"].items()),
        "",
        "## Training",
        "",
        f"- Command: `{t['command']}`",
        f"- Seed {t['seed']}, {t['envs']} environments; {layouts}, {env['density']} density, "
        f"`{env['randomization']}` randomization, people `{env['people_behaviour']}`",
        *budget_lines,
        f"- Commit: {commit_line}",
        "",
        "## Observation and action",
        "",
        f"- `scan` [batch, {scan['stack']}, {scan['beams']}] float32: {_scan_history(scan['stack'], spacing, period)}, "
        f"oldest first, {scan['beams']} beams from {scan['angle_min_rad']:.4f} rad every "
        f"{scan['angle_increment_rad']:.6f} rad, ranges clipped to [{scan['range_min_m']:g}, "
        f"{scan['range_max_m']:g}] m and divided by {scan['range_max_m']:g} (no return reads 1)",
        f"- `proprio` [batch, {len(deploy['proprio_fields'])}] float32: "
        f"{', '.join(deploy['proprio_fields'])} (speed / {deploy['max_linear_speed_mps']:g} m/s, "
        f"yaw rate / {deploy['max_angular_speed_radps']:g} rad/s, subgoal in the robot frame"
        f"{_last_command_text(deploy['proprio_fields'])})",
        f"- `action` [batch, 2]: v in [{low[0]:g}, {high[0]:g}] m/s, w in [{low[1]:g}, {high[1]:g}] rad/s, "
        f"every {period:g} s",
        "",
        "## Evaluation",
        "",
    ]
    if card["evaluation"]:
        lines += [
            "Rates in % and near-misses per episode, with 95% intervals (Wilson; bootstrap for the mean).",
            "",
            "| policy | density | layout | randomization | people | episodes | success (%) | collision (%) "
            "| near-misses / episode | seeds |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in card["evaluation"]:
            seeds_text = "-" if not r["seeds"] else ", ".join(map(str, r["seeds"]))
            lines.append(
                f"| {r['policy']} | {r['density']} | {r.get('layout_preset') or '-'} | {r['randomization']} "
                f"| {r['people']} | {r['episodes']} "
                f"| {_pct(r['success_rate'], r['success_rate_ci'])} "
                f"| {_pct(r['collision_rate'], r['collision_rate_ci'])} "
                f"| {_mean(r['near_misses_per_episode'], r['near_misses_per_episode_ci'])} | {seeds_text} |"
            )
        sources = sorted({r["source"] for r in card["evaluation"]})
        lines += ["", f"From {', '.join(f'`{s}`' for s in sources)}."]
    else:
        lines.append("Not evaluated yet.")
    lines += [
        "",
        "## How to run it",
        "",
        f"    warehouse-mj eval --policy {onnx} --episodes 1000 --density low,medium,high --seed 0 --out runs/eval",
        f"    warehouse-mj render --policy {onnx} --seed 0 --density high --episode 0 --out videos/ep0.mp4",
        "",
        "On a robot (numpy and onnxruntime only):",
        "",
        "    from warehouse_mj.deploy import LaserScan, PolicyRunner",
        "",
        f'    runner = PolicyRunner.from_file("{onnx}")',
        "    runner.reset()  # at the start of every navigation goal",
        "    scan = LaserScan(msg.ranges, msg.angle_min, msg.angle_increment, msg.range_min, msg.range_max)",
        "    v, w = runner.act(scan, speed_mps=odom_v, yaw_rate_radps=odom_w, subgoal_xy_m=subgoal_in_robot_frame)[0]",
        "",
        "This card is written by `tools/ship_policy.py`; rerun it to re-ship, do not edit it by hand.",
        "",
    ]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "run", type=Path, nargs="?", metavar="RUN_DIR", help="a training run folder (warehouse-mj train --out)"
    )
    parser.add_argument("--checkpoint", help="the checkpoint in RUN_DIR, e.g. model_849.pt")
    parser.add_argument("--name", help="the shipped policy's folder name, e.g. near_miss")
    parser.add_argument(
        "--recard",
        type=Path,
        metavar="FOLDER",
        help="a shipped policy's folder: rewrite its card (its evaluation too with --eval-summary)",
    )
    parser.add_argument(
        "--eval-summary", type=Path, nargs="+", default=[], metavar="SUMMARY", help="eval summary.json files"
    )
    parser.add_argument("--note", help="a line for the card, e.g. why this checkpoint")
    parser.add_argument("--policies-dir", type=Path, default=POLICIES_DIR, help="default: training/policies")
    parser.add_argument(
        "--run-commit", help="the commit the run started on, for runs older than run_info.json (which records it)"
    )
    args = parser.parse_args(argv)
    if args.recard is not None:
        if args.run is not None or args.checkpoint or args.name:
            parser.error("--recard takes no RUN_DIR, --checkpoint or --name")
        try:
            recard(args.recard, args.eval_summary, args.note)
        except UserError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        what = f"the evaluation ({len(args.eval_summary)} summaries)" if args.eval_summary else "the card"
        print(f"rewrote {what} of {args.recard}/")
        return 0
    if args.run is None or not args.checkpoint or not args.name:
        parser.error("RUN_DIR, --checkpoint and --name are required (or --recard FOLDER)")
    try:
        target = ship(
            args.run, args.checkpoint, args.name, args.eval_summary, args.note, args.policies_dir, args.run_commit
        )
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    card = json.loads((target / CARD_JSON).read_text())
    sizes = ", ".join(f"{f} {v['bytes'] / 1e6:.2f} MB" for f, v in card["files"].items())
    print(f"shipped {args.run / args.checkpoint} as {target}/ ({sizes})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
