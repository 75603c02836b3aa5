from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch
from tensordict import TensorDict

from training.checkpoint import (
    FORMAT_VERSION,
    TorchPolicy,
    load_actor,
    policy_metadata,
    read_checkpoint,
    save_policy_checkpoint,
)
from training.export import OnnxPolicy, export_onnx
from training.models import ScanModel, default_actor_cfg, default_critic_cfg, squash_actions
from warehouse_mj.errors import UserError
from warehouse_mj.observation import PROPRIO_DIM, SCAN_STACK
from warehouse_mj.policies import load_policy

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
    assert meta["actor_cfg"]["class_name"] == "training.models:ScanModel"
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


def test_onnx_export_matches_torch(trained):
    onnx_policy = OnnxPolicy(trained["onnx"], 16)
    torch_policy = TorchPolicy(trained["path"], 16)
    for n, seed in ((16, 0), (1, 1), (64, 2)):  # the batch axis is dynamic
        obs = obs_np(n, trained["beams"], seed)
        np.testing.assert_allclose(onnx_policy.act(obs), torch_policy.act(obs), atol=1e-5)
    assert onnx_policy.name == "nav_policy"
    assert onnx_policy.act(obs).dtype == np.float64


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


def test_load_policy_returns_both_kinds(trained, robot):
    torch_policy = load_policy(str(trained["path"]), 4, robot, 0.1)
    onnx_policy = load_policy(str(trained["onnx"]), 4, robot, 0.1)
    assert isinstance(torch_policy, TorchPolicy) and isinstance(onnx_policy, OnnxPolicy)
    obs = obs_np(4, trained["beams"])
    np.testing.assert_allclose(torch_policy.act(obs), onnx_policy.act(obs), atol=1e-5)


def assert_one_line_user_error(fn, match: str) -> None:
    with pytest.raises(UserError, match=match) as info:
        fn()
    assert "\n" not in str(info.value)


def test_missing_files(tmp_path):
    assert_one_line_user_error(lambda: load_actor(tmp_path / "nope.pt"), "no checkpoint")
    assert_one_line_user_error(lambda: TorchPolicy(tmp_path / "nope.pt", 1), "no checkpoint")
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
        (lambda d: meta(d)["actor_cfg"].update(class_name="training.models:Nope"), "unknown model class"),
        (lambda d: meta(d)["actor_cfg"].update(class_name="os:system"), "refusing to import"),
        (lambda d: meta(d)["actor_cfg"].update(class_name="training.models:ScanEncoder"), "is not a MLPModel"),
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
    assert_one_line_user_error(lambda: OnnxPolicy(corrupt, 1), "not a loadable ONNX model")
    foreign = tmp_path / "foreign.onnx"
    model = onnx.load(str(trained["onnx"]))
    del model.metadata_props[:]
    foreign.write_bytes(model.SerializeToString())
    assert_one_line_user_error(lambda: OnnxPolicy(foreign, 1), "not a warehouse-mj policy export")
    assert_one_line_user_error(lambda: export_onnx(tmp_path / "nope.pt", tmp_path / "x.onnx"), "no checkpoint")


def test_policy_refuses_mismatched_observations(trained):
    obs = obs_np(2, trained["beams"])
    halved = {**obs, "scan": obs["scan"][:, :, ::2]}
    for policy in (TorchPolicy(trained["path"], 2), OnnxPolicy(trained["onnx"], 2)):
        assert_one_line_user_error(lambda policy=policy: policy.act(halved), "expects scan of shape")
        assert_one_line_user_error(lambda policy=policy: policy.act({"scan": obs["scan"]}), "lacks")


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


def test_onnx_policies_run_without_torch(trained, robot):
    code = (
        "import sys, numpy as np\n"
        "from warehouse_mj.policies import load_policy\n"
        "from warehouse_mj.robot import load_robot_spec\n"
        f"p = load_policy({str(trained['onnx'])!r}, 2, load_robot_spec(), 0.1)\n"
        f"p.act({{'scan': np.ones((2, {SCAN_STACK}, {trained['beams']}), np.float32), "
        f"'proprio': np.zeros((2, {PROPRIO_DIM}), np.float32)}})\n"
        "assert 'torch' not in sys.modules, 'torch was imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[2])
