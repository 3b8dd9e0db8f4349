"""``atsg train`` on a tiny product, for seconds: the data it makes, the loss falling, the ONNX export
read back by the onnx detector, resuming, and its bad input."""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import pytest

from atsg.catalog import parse_catalog
from atsg.detect import DetectorInput
from atsg.detect.onnx import create as create_onnx
from atsg.errors import DetectorError, InputError
from atsg.train import pasted_data, require_torch
from atsg.train.metrics import mean_ap
from atsg.train.paste import outline_mask, paste_sample
from atsg.train.targets import fit, targets
from tests.test_detect import CATALOG_YAML, catalog, draw, image_of, write_catalog
from tests.test_run import run_cli

torch = pytest.importorskip("torch")

TEMPLATES = {n: [draw(n)] for n in catalog().names}


def test_pasted_sheets_label_what_shows_of_each_part() -> None:
    rng = random.Random(3)
    sample = paste_sample({0: [draw("plate")], 1: [draw("wheel")]}, rng, parts=(6, 6))
    h, w = sample.pixels.shape
    assert sample.objects and all(0 <= b[0] < b[2] <= w and 0 <= b[1] < b[3] <= h for _, b in sample.objects)
    for _, (x1, y1, x2, y2) in sample.objects:  # a labelled box holds ink
        assert (sample.pixels[int(y1):int(y2), int(x1):int(x2)] < 160).any()
    mask = outline_mask(draw("plate"))
    assert mask[50, 80] == 255 and mask[0, 0] == 0  # the plate's face is inside its outline


def test_targets_peak_at_object_centres() -> None:
    heat, sides, weight = targets([(1, (16.0, 16.0, 48.0, 48.0))], 2, (8, 8), 8)
    assert heat[1].max() == 1.0 and heat[1, 4, 4] == 1.0 and heat[0].max() == 0.0
    assert weight[4, 4] == 1.0
    np.testing.assert_allclose(np.exp(sides[:, 4, 4]) * 8, [20.0, 20.0, 12.0, 12.0], rtol=1e-5)


def test_fit_places_boxes_as_the_letterbox_does() -> None:
    cat = catalog()
    train, _ = pasted_data(TEMPLATES, cat, seed=0, images=2)
    pixels, objects = fit(train[0], (128, 128), None)
    h, w = train[0].pixels.shape
    r = min(128 / w, 128 / h)
    assert pixels.shape == (1, 128, 128)
    assert len(objects) <= len(train[0].objects)
    if objects:
        _, box = objects[0]
        assert box[2] - box[0] == pytest.approx((train[0].objects[0][1][2] - train[0].objects[0][1][0]) * r, abs=1)


def test_mean_ap_scores_perfect_and_wrong_detections() -> None:
    truth = [[(0, (0.0, 0.0, 10.0, 10.0))], [(1, (5.0, 5.0, 20.0, 20.0))]]
    assert mean_ap([[(0, 0.9, (0.0, 0.0, 10.0, 10.0))], [(1, 0.8, (5.0, 5.0, 20.0, 20.0))]], truth, 2) == 1.0
    assert mean_ap([[(1, 0.9, (0.0, 0.0, 10.0, 10.0))], []], truth, 2) == 0.0


@pytest.mark.slow
def test_training_lowers_the_loss_and_the_export_reads_back(tmp_path: Path) -> None:
    from atsg.train.export import onnx_bytes
    from atsg.train.loop import Config, start, train

    cat = catalog()
    train_set, val_set = pasted_data(TEMPLATES, cat, seed=0, images=12)
    config = Config(cat.names, (96, 96), width=4, epochs=3, steps=5, batch=4, lr=5e-3, seed=1, warmup=3,
                    threads=1)
    state = train(start(config), config, train_set, val_set[:1])
    losses = [e.loss for e in state.history]
    assert len(losses) == 3 and losses[-1] < losses[0]
    path = tmp_path / "model.onnx"
    path.write_bytes(onnx_bytes(state.net, cat.names, config.size))
    det = create_onnx(DetectorInput(cat, model=path, threshold=0.0))
    assert det.names == cat.names and det.size == (96, 96)
    found = det(image_of(train_set[0].pixels))
    assert all(d.label in cat.names and d.box is not None for d in found)

    again = train(start(config), config, train_set, val_set[:1])  # the same seed, the same run
    assert [e.loss for e in again.history] == losses


def test_a_trained_model_for_another_catalog_names_the_first_mismatch(tmp_path: Path) -> None:
    from atsg.train.export import onnx_bytes
    from atsg.train.net import Net

    path = tmp_path / "model.onnx"
    path.write_bytes(onnx_bytes(Net(5, 4), ("star", "tube", "wheel", "plate", "screw"), (64, 64)))
    with pytest.raises(DetectorError) as err:
        create_onnx(DetectorInput(catalog(), model=path))
    assert "class 2 is 'wheel', the catalog's type 2 is 'plate'" in str(err.value) and str(path) in str(err.value)


@pytest.mark.slow
def test_atsg_train_writes_the_model_only_when_complete_and_resumes(tmp_path: Path) -> None:
    cat_path = write_catalog(tmp_path / "cart")
    out = tmp_path / "model"
    args: list[str | Path] = ["train", "--catalog", cat_path, "--out", out, "--steps", "3", "--batch", "2",
                              "--size", "64",
            "--width", "4", "--images", "8", "--threads", "1"]
    code, stdout, stderr = run_cli(*args, "--epochs", "2")
    assert code == 0, stderr
    assert "cart: trained 2 epochs" in stdout and (out / "model.onnx").is_file() and (out / "train.png").is_file()
    first = json.loads((out / "train.json").read_text())
    assert first["complete"] and len(first["history"]) == 2 and first["classes"] == list(catalog().names)
    code, stdout, stderr = run_cli(*args, "--epochs", "3", "--resume")
    assert code == 0, stderr
    history = json.loads((out / "train.json").read_text())["history"]
    assert [h["epoch"] for h in history] == [1, 2, 3] and history[:2] == first["history"]
    assert create_onnx(DetectorInput(catalog(), cat_path, model=out / "model.onnx")).names == catalog().names


@pytest.mark.parametrize(("case", "message"), [
    ("missing", "template of 'plate': no such file"),
    ("empty", "template of 'plate': the file is empty"),
    ("none", "part type 'plate' has no template image to train on"),
    ("resume", "--resume: no checkpoint.pt to continue from"),
])
def test_bad_training_input_is_one_line_and_exit_2(tmp_path: Path, case: str, message: str) -> None:
    cat_path = write_catalog(tmp_path / "cart")
    if case == "missing":
        (tmp_path / "cart" / "templates" / "plate.png").unlink()
    elif case == "empty":
        (tmp_path / "cart" / "templates" / "plate.png").write_bytes(b"")
    elif case == "none":
        cat_path.write_text(CATALOG_YAML.replace(", templates: [templates/plate.png]", ""))
    extra = ["--resume"] if case == "resume" else []
    code, _, stderr = run_cli("train", "--catalog", cat_path, "--out", tmp_path / "m", *extra)
    assert code == 2 and message in stderr and len(stderr.strip().splitlines()) == 1
    assert not (tmp_path / "m" / "model.onnx").exists()


def test_training_without_torch_names_the_extra(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "torch" else real(name, *a))
    with pytest.raises(InputError, match=r"pip install 'atsg\[train\]'"):
        require_torch()
    code, _, stderr = run_cli("train", "--catalog", write_catalog(tmp_path / "cart"), "--out", tmp_path / "m")
    assert code == 2 and "atsg[train]" in stderr


def test_a_product_and_a_catalog_of_other_types_are_refused() -> None:
    from atsg.synth import read_product
    from atsg.train import synth_data

    other = parse_catalog({"product": "x", "parts": {"seat": {"role": "body", "rank": 1, "count": 1,
                                                               "hand": "gripper"}},
                           "actions": [{"main": "*", "part": "*", "motion": "place"}]})
    with pytest.raises(InputError, match="differ"):
        synth_data(read_product("stool"), other, 0, images=1)
