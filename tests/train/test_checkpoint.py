from __future__ import annotations

import io
import json
import sys
import tomllib
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch
from tensordict import TensorDict

from warehouse_mj.deploy import DeploySpec, OnnxGraph, OnnxPolicy
from warehouse_mj.errors import UserError
from warehouse_mj.observation import PROPRIO_DIM, SCAN_STACK
from warehouse_mj.policies import LOADER_GROUP, find_policy_loader, load_policy
from warehouse_mj_train.checkpoint import (
    FORMAT_VERSION,
    TorchPolicy,
    load_actor,
    policy_metadata,
    read_checkpoint,
    save_policy_checkpoint,
)
from warehouse_mj_train.export import export_onnx
from warehouse_mj_train.models import ScanModel, default_actor_cfg, default_critic_cfg, squash_actions

PYPROJECT = Path(__file__).parents[2] / "pyproject.toml"

LOW, HIGH = np.array([0.0, -2.0]), np.array([1.5, 2.0])
GROUPS = {"actor": ["scan", "proprio"], "critic": ["scan", "proprio"]}


def obs_np(n: int, beams: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    scan = rng.random((n, SCAN_STACK, beams), dtype=np.float32)
    scan[:, :, :20] *= 0.1  # something in the near field
    proprio = rng.normal(size=(n, PROPRIO_DIM)).astype(np.float32) * [0.3, 0.5, 2.0, 1.5]
    return {"scan": scan, "proprio": proprio.astype(np.float32)}


def as_td(obs: dict[str, np.ndarray]) -> TensorDict:
    return TensorDict({k: torch.from_numpy(v) for k, v in obs.items()}, batch_size=[len(obs["scan"])])


@pytest.fixture(scope="module")
def trained(robot, tmp_path_factory) -> dict:
    """A checkpoint of an actor with non-trivial weights and normaliser statistics, and its ONNX export."""
    beams = robot.lidar_beams
    shapes = {"scan": (SCAN_STACK, beams), "proprio": (PROPRIO_DIM,)}
    torch.manual_seed(1)
    template = as_td(obs_np(2, beams))
    cfg = default_actor_cfg()
    actor = ScanModel(template, GROUPS, "actor", 2, **{k: v for k, v in cfg.items() if k != "class_name"})
    critic_cfg = default_critic_cfg()
    critic = ScanModel(template, GROUPS, "critic", 1, **{k: v for k, v in critic_cfg.items() if k != "class_name"})
    with torch.no_grad():
        actor.mlp[-1].weight.mul_(20.0)  # push some actions towards the box's edges
    actor.train()
    actor.update_normalization(as_td(obs_np(256, beams, seed=3)))
    actor.eval()
    folder = tmp_path_factory.mktemp("policy")
    path = save_policy_checkpoint(
        folder / "nav_policy.pt",
        actor,
        cfg,
        LOW,
        HIGH,
        shapes,
        extra={"seed": 7, "note": "test"},
        critic=critic,
        iteration=12,
    )
    onnx_path = export_onnx(path, folder / "nav_policy.onnx")
    return {"actor": actor, "path": path, "onnx": onnx_path, "beams": beams, "folder": folder, "shapes": shapes}


def test_checkpoint_is_rsl_rl_format_with_metadata(trained):
    loaded, meta = read_checkpoint(trained["path"])
    assert {"actor_state_dict", "critic_state_dict", "iter", "infos"} <= loaded.keys()
    assert loaded["iter"] == 12
    assert meta["version"] == FORMAT_VERSION
    assert meta["actor_cfg"]["class_name"] == "warehouse_mj_train.models:ScanModel"
    assert meta["obs_groups"] == ["scan", "proprio"]
    assert meta["obs_shapes"] == {"scan": [SCAN_STACK, trained["beams"]], "proprio": [PROPRIO_DIM]}
    assert meta["action_low"] == [0.0, -2.0] and meta["action_high"] == [1.5, 2.0]
    assert meta["extra"] == {"seed": 7, "note": "test"}
    assert not [p for p in trained["folder"].iterdir() if p.name.endswith(".tmp")]


def test_round_trip_gives_the_models_actions(trained):
    actor, _ = load_actor(trained["path"])
    for k, v in trained["actor"].state_dict().items():
        assert torch.equal(actor.state_dict()[k], v), k
    obs = obs_np(16, trained["beams"])
    with torch.inference_mode():
        expected = squash_actions(trained["actor"](as_td(obs)), torch.tensor(LOW), torch.tensor(HIGH)).numpy()
    policy = TorchPolicy(trained["path"], 16)
    policy.reset(np.ones(16, dtype=bool))
    actions = policy.act(obs)
    assert policy.name == "nav_policy"
    assert actions.shape == (16, 2) and actions.dtype == np.float64
    np.testing.assert_allclose(actions, expected, atol=1e-6)
    assert np.all(actions >= LOW) and np.all(actions <= HIGH)
    assert np.ptp(actions[:, 0]) > 0.1  # the test actor is not constant


def test_a_torch_policy_runs_on_one_torch_thread_as_the_onnx_policy_does(trained):
    """Evaluation runs a policy per worker process: torch's thread per core in each oversubscribed the cores."""
    threads = torch.get_num_threads()
    try:
        torch.set_num_threads(2)
        TorchPolicy(trained["path"], 4)
        assert torch.get_num_threads() == 1
        TorchPolicy(trained["path"], 4, threads=2)
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(threads)


def test_onnx_export_matches_torch(trained):
    graph = OnnxGraph(trained["onnx"])
    torch_policy = TorchPolicy(trained["path"], 16)
    for n, seed in ((16, 0), (1, 1), (64, 2)):  # the batch axis is dynamic
        obs = obs_np(n, trained["beams"], seed)
        np.testing.assert_allclose(graph.run(obs), torch_policy.act(obs), atol=1e-5)
    assert graph.run(obs).dtype == np.float64


def test_onnx_records_what_the_runner_needs(trained, robot):
    info = json.loads(onnx.load(str(trained["onnx"])).metadata_props[0].value)
    assert info["actor_cfg"]["class_name"] == "warehouse_mj_train.models:ScanModel"
    assert info["deploy"] == DeploySpec.from_robot(robot).to_dict()
    assert info["deploy"]["scan"] == {
        "beams": robot.lidar_beams,
        "angle_min_rad": robot.lidar_angle_min_rad,
        "angle_increment_rad": robot.lidar_angle_increment_rad,
        "range_min_m": robot.lidar_range_min_m,
        "range_max_m": robot.lidar_range_max_m,
        "no_return_m": robot.lidar_no_return_m,
        "stack": SCAN_STACK,
    }
    assert info["deploy"]["action_low"] == [0.0, -robot.max_angular_speed_radps]
    assert info["deploy"]["action_high"] == [robot.max_linear_speed_mps, robot.max_angular_speed_radps]
    assert OnnxGraph(trained["onnx"]).spec == DeploySpec.from_robot(robot)


def test_export_refuses_a_robot_the_actor_does_not_fit(trained, robot, tmp_path):
    import dataclasses

    fewer_beams = dataclasses.replace(robot, lidar_beams=180)
    assert_one_line_user_error(lambda: export_onnx(trained["path"], tmp_path / "a.onnx", fewer_beams), "scan")
    shorter = dataclasses.replace(robot, lidar_range_max_m=8.0)
    assert_one_line_user_error(lambda: export_onnx(trained["path"], tmp_path / "b.onnx", shorter), "12.0 m scan")
    assert not list(tmp_path.iterdir())


def test_onnx_file_is_self_contained_with_named_dynamic_io(trained):
    assert not Path(f"{trained['onnx']}.data").exists()
    model = onnx.load(str(trained["onnx"]))
    dims = {
        v.name: [d.dim_param or d.dim_value for d in v.type.tensor_type.shape.dim]
        for v in [*model.graph.input, *model.graph.output]
    }
    beams = trained["beams"]
    assert dims["scan"][1:] == [SCAN_STACK, beams] and dims["proprio"][1:] == [PROPRIO_DIM]
    assert dims["action"][1:] == [2]
    assert isinstance(dims["scan"][0], str) and dims["scan"][0] == dims["action"][0]
    assert any(n.op_type == "Conv" for n in model.graph.node)  # the encoder is in the graph


def declared_loaders() -> list[EntryPoint]:
    """The policy loaders pyproject.toml registers, as the installed metadata will list them."""
    declared = tomllib.loads(PYPROJECT.read_text())["project"]["entry-points"][LOADER_GROUP]
    return [EntryPoint(name, value, LOADER_GROUP) for name, value in declared.items()]


def test_pyproject_registers_the_checkpoint_loader(trained):
    loader = find_policy_loader("pt", declared_loaders())
    assert loader is TorchPolicy
    policy = loader(trained["path"], 4)
    obs = obs_np(4, trained["beams"])
    np.testing.assert_allclose(policy.act(obs), OnnxGraph(trained["onnx"]).run(obs), atol=1e-5)


def test_the_installed_entry_point_is_the_declared_one():
    installed = [ep for ep in entry_points(group=LOADER_GROUP) if ep.name == "pt"]
    if not installed:
        pytest.skip("the installed warehouse-mj metadata predates the entry point: reinstall (pip install -e .)")
    assert [ep.value for ep in installed] == [ep.value for ep in declared_loaders() if ep.name == "pt"]
    assert find_policy_loader("pt") is TorchPolicy


def test_load_policy_opens_onnx_through_the_deploy_runner(trained, robot):
    policy = load_policy(str(trained["onnx"]), 4, robot, 0.1)
    assert isinstance(policy, OnnxPolicy) and policy.name == "nav_policy"
    assert policy.runner.num_robots == 4


def test_loader_lookup_failures_are_one_line(tmp_path):
    assert_one_line_user_error(lambda: find_policy_loader("pt", []), "no loader for .pt policies is installed")
    missing = EntryPoint("pt", "warehouse_mj_train_not_here.checkpoint:TorchPolicy", LOADER_GROUP)
    assert_one_line_user_error(lambda: find_policy_loader("pt", [missing]), "cannot be imported here")
    other = EntryPoint("pt", "warehouse_mj_train.export:export_onnx", LOADER_GROUP)
    assert_one_line_user_error(lambda: find_policy_loader("pt", [*declared_loaders(), other]), "several loaders")


def assert_one_line_user_error(fn, match: str) -> None:
    with pytest.raises(UserError, match=match) as info:
        fn()
    assert "\n" not in str(info.value)


def test_missing_files(tmp_path):
    assert_one_line_user_error(lambda: load_actor(tmp_path / "nope.pt"), "no checkpoint")
    assert_one_line_user_error(lambda: TorchPolicy(tmp_path / "nope.pt", 1), "no checkpoint")
    assert_one_line_user_error(lambda: OnnxGraph(tmp_path / "nope.onnx"), "no ONNX policy")
    assert_one_line_user_error(lambda: OnnxPolicy(tmp_path / "nope.onnx", 1), "no ONNX policy")


def test_text_file_named_pt(tmp_path):
    path = tmp_path / "notes.pt"
    path.write_text("these are not weights\n")
    assert_one_line_user_error(lambda: TorchPolicy(path, 1), "not a loadable PyTorch checkpoint")


def test_torch_files_that_are_not_ours(tmp_path, trained):
    plain = tmp_path / "rsl.pt"
    loaded, _ = read_checkpoint(trained["path"])
    torch.save({"actor_state_dict": loaded["actor_state_dict"], "iter": 3, "infos": None}, plain)
    assert_one_line_user_error(lambda: load_actor(plain), "not a warehouse-mj policy checkpoint")
    tensor = tmp_path / "tensor.pt"
    torch.save(torch.zeros(3), tensor)
    assert_one_line_user_error(lambda: load_actor(tensor), "not a warehouse-mj checkpoint")
    unsafe = tmp_path / "unsafe.pt"
    torch.save({"infos": {"warehouse_mj": io.BytesIO()}}, unsafe)
    assert_one_line_user_error(lambda: load_actor(unsafe), "not unpickled")


def tampered(trained, tmp_path, edit) -> Path:
    loaded, _ = read_checkpoint(trained["path"])
    edit(loaded)
    path = tmp_path / "tampered.pt"
    torch.save(loaded, path)
    return path


def test_bad_metadata_and_weights(trained, tmp_path):
    def meta(d):
        return d["infos"]["warehouse_mj"]

    cases = [
        (lambda d: meta(d).pop("action_low"), "lacks action_low"),
        (lambda d: meta(d).update(version=FORMAT_VERSION + 1), "newer"),
        (lambda d: meta(d)["actor_cfg"].update(class_name="warehouse_mj_train.models:Nope"), "unknown model class"),
        (lambda d: meta(d)["actor_cfg"].update(class_name="training.models:Nope"), "unknown model class"),
        (lambda d: meta(d)["actor_cfg"].update(class_name="os:system"), "refusing to import"),
        (lambda d: meta(d)["actor_cfg"].update(class_name="trainingx.models:ScanModel"), "refusing to import"),
        (lambda d: meta(d)["actor_cfg"].update(class_name="warehouse_mj_train.models:ScanEncoder"), "not a MLPModel"),
        (lambda d: meta(d)["actor_cfg"].update(encoder_channels=[4, 16]), "shape mismatch"),
        (lambda d: meta(d)["actor_cfg"].update(bogus=1), "cannot build"),
        (lambda d: d["actor_state_dict"].pop("mlp.0.weight"), "missing: mlp.0.weight"),
        (lambda d: meta(d).update(action_high=[1.5]), "action box"),
    ]
    for edit, match in cases:
        assert_one_line_user_error(lambda edit=edit: load_actor(tampered(trained, tmp_path, edit)), match)


def test_corrupt_and_foreign_onnx(tmp_path, trained):
    corrupt = tmp_path / "broken.onnx"
    corrupt.write_bytes(trained["onnx"].read_bytes()[:5000])
    assert_one_line_user_error(lambda: OnnxGraph(corrupt), "not a loadable ONNX model")
    foreign = tmp_path / "foreign.onnx"
    model = onnx.load(str(trained["onnx"]))
    del model.metadata_props[:]
    foreign.write_bytes(model.SerializeToString())
    assert_one_line_user_error(lambda: OnnxGraph(foreign), "not a warehouse-mj policy export")
    assert_one_line_user_error(lambda: export_onnx(tmp_path / "nope.pt", tmp_path / "x.onnx"), "no checkpoint")


def test_policy_refuses_mismatched_observations(trained):
    obs = obs_np(2, trained["beams"])
    halved = {**obs, "scan": obs["scan"][:, :, ::2]}
    for act in (TorchPolicy(trained["path"], 2).act, OnnxGraph(trained["onnx"]).run):
        assert_one_line_user_error(lambda act=act: act(halved), "expects scan of shape")
        assert_one_line_user_error(lambda act=act: act({"scan": obs["scan"]}), "lacks")


def test_save_refuses_what_would_not_load(trained, tmp_path):
    actor = trained["actor"]
    shapes = trained["shapes"]
    with pytest.raises(TypeError, match="plain data"):
        save_policy_checkpoint(tmp_path / "a.pt", actor, default_actor_cfg(), LOW, HIGH, shapes, extra={"x": object()})
    with pytest.raises(ValueError, match="refusing to save"):
        wrong = {**default_actor_cfg(), "hidden_dims": [64]}
        save_policy_checkpoint(tmp_path / "b.pt", actor, wrong, LOW, HIGH, shapes)
    with pytest.raises(ValueError, match="low < high"):
        policy_metadata(default_actor_cfg(), HIGH, LOW, shapes)
    assert not list(tmp_path.iterdir())


def test_checkpoints_written_before_the_rename_still_load(trained, tmp_path):
    """A file of the old package name: classes "training.models:..." and no recorded range_max_m."""

    def legacy(d):
        cfg = d["infos"]["warehouse_mj"]["actor_cfg"]
        cfg["class_name"] = "training.models:ScanModel"
        del cfg["range_max_m"]  # the models' default then, not recorded

    path = tampered(trained, tmp_path, legacy)
    raw = torch.load(path, weights_only=True)["infos"]["warehouse_mj"]["actor_cfg"]
    assert raw["class_name"] == "training.models:ScanModel" and "range_max_m" not in raw
    _, meta = load_actor(path)
    assert meta["actor_cfg"]["class_name"] == "warehouse_mj_train.models:ScanModel"
    obs = obs_np(8, trained["beams"])
    np.testing.assert_array_equal(TorchPolicy(path, 8).act(obs), TorchPolicy(trained["path"], 8).act(obs))
    assert "training" not in sys.modules  # the legacy name is mapped, never imported
    exported = export_onnx(path, tmp_path / "legacy.onnx")  # and re-exports under today's name
    assert OnnxGraph(exported).meta["actor_cfg"]["class_name"] == "warehouse_mj_train.models:ScanModel"
