"""``atsg train``: make the training images, train the detector, export ``DIR/model.onnx``.

Writes into ``--out``: ``checkpoint.pt`` and ``train.json`` after every epoch (so that ``--resume``
continues an interrupted run), and when the run is complete ``model.onnx``, the final ``train.json``
(loss and validation mAP@0.5 per epoch) and ``train.png`` (their plot). The model is written only
then, and only after it was read back by the onnx detector.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..errors import InputError
from ..io.catalog import read_catalog
from ..io.files import write_atomically
from .common import handled

if TYPE_CHECKING:
    from ..catalog import Catalog
    from ..train.loop import Config, State

SCHEMA = "atsg-train/1"


def _templates(cat: Catalog, catalog_path: Path) -> dict[str, list[Any]]:
    from ..detect.config import DetectorConfig
    from ..detect.template import load_template

    config, root = DetectorConfig(), catalog_path.parent
    return {p.name: [load_template(p.name, root / rel, config, root).grey for rel in p.templates]
            for p in cat.parts}


def train_json(state: State, config: Config, source: str, complete: bool) -> str:
    """Return ``train.json``: the run's settings and its figures per epoch."""
    return json.dumps({
        "schema": SCHEMA, "complete": complete, "source": source, "classes": list(config.classes),
        "size": list(config.size), "width": config.width, "epochs": config.epochs, "steps": config.steps,
        "batch": config.batch, "seed": config.seed, "budget_minutes": config.budget / 60,
        "seconds": round(state.seconds, 1), "stopped": state.stopped, "best_map50": round(state.best_map, 4),
        "history": [{"epoch": e.epoch, "loss": round(e.loss, 4), "map50": round(e.map50, 4),
                     "seconds": round(e.seconds, 1), "batches": e.steps} for e in state.history],
    }, indent=1) + "\n"


def plot(state: State) -> bytes:
    """Return ``train.png``: the training loss and the validation mAP@0.5 per epoch."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    epochs = [e.epoch for e in state.history]
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    ax.plot(epochs, [e.loss for e in state.history], color="tab:red", label="loss")
    ax.set_xlabel("epoch")
    ax.set_ylabel("training loss", color="tab:red")
    right = ax.twinx()
    right.plot(epochs, [e.map50 for e in state.history], color="tab:blue", label="mAP@0.5")
    right.set_ylabel("validation mAP@0.5", color="tab:blue")
    right.set_ylim(0, 1)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


@handled
def train(
    catalog: Annotated[Path, typer.Option(
        "--catalog", "-c", help="The product's catalog (YAML): its types are the classes.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write model.onnx, train.json, train.png.")],
    product: Annotated[str | None, typer.Option(
        help="A product description (YAML) or bundled product to draw training steps from; "
             "without it, the catalog's templates are pasted among clutter.")] = None,
    time_budget: Annotated[float, typer.Option(
        min=0.0, help="Stop training after this many minutes, making the images included (0: none).")] = 20.0,
    epochs: Annotated[int, typer.Option(
        min=1, max=1000, help="Epochs to train (the time budget may end it sooner).")] = 60,
    steps: Annotated[int, typer.Option(min=1, max=100_000, help="Batches per epoch.")] = 40,
    batch: Annotated[int, typer.Option(min=1, max=256, help="Images per batch.")] = 8,
    size: Annotated[int, typer.Option(min=64, max=2048, help="Input width and height (a multiple of 32).")] = 448,
    width: Annotated[int, typer.Option(min=4, max=128, help="Channels of the network's first stage.")] = 8,
    images: Annotated[int, typer.Option(min=4, max=100_000, help="Training images to make.")] = 150,
    seed: Annotated[int, typer.Option(help="Seeds the images, the weights and the batches.")] = 0,
    threads: Annotated[int, typer.Option(min=1, max=64, help="Threads torch may use.")] = 2,
    resume: Annotated[bool, typer.Option("--resume", help="Continue the run whose checkpoint is in --out.")] = False,
) -> None:
    """Train a detector for the catalog's part types and export it to ONNX (needs atsg[train])."""
    from ..train import pasted_data, require_torch, synth_data

    require_torch()
    if size % 32:
        raise InputError(f"--size: {size} is not a multiple of 32")
    import time

    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    cat = read_catalog(catalog)
    the_product = None
    if product is not None:
        from ..synth.writer import read_product

        the_product = read_product(product)
    else:
        templates = _templates(cat, catalog)
    checkpoint = out / "checkpoint.pt"
    if resume and not checkpoint.is_file():
        raise InputError("--resume: no checkpoint.pt to continue from", out)

    import torch

    from ..train.export import onnx_bytes
    from ..train.loop import Config, start
    from ..train.loop import resume as resume_run
    from ..train.loop import train as train_loop

    console = Console(stderr=True)
    t0 = time.monotonic()
    progress = Progress(TextColumn("{task.description:<12}"), BarColumn(), TextColumn("{task.fields[note]}"),
                        TimeElapsedColumn(), console=console, disable=not console.is_terminal)
    with progress:
        if the_product is not None:
            task = progress.add_task("drawing", total=None, note="")
            train_set, val_set = synth_data(the_product, cat, seed, images, lambda: progress.advance(task))
            source = f"steps drawn from the product {the_product.name!r}"
        else:
            train_set, val_set = pasted_data(templates, cat, seed, images)
            source = "the catalog's templates pasted among clutter"
        made = time.monotonic() - t0
        config = Config(cat.names, (size, size), width, epochs, steps, batch, seed=seed, budget=time_budget * 60,
                        threads=threads)
        if resume:
            try:
                state = resume_run(config, torch.load(checkpoint, weights_only=False))
            except (ValueError, RuntimeError, KeyError, OSError) as exc:
                raise InputError(f"--resume: {str(exc).splitlines()[0]}", checkpoint) from None
        else:
            state = start(config)
        task = progress.add_task("training", total=epochs * steps, completed=len(state.history) * steps, note="")

        def step(epoch: int, k: int, loss: float) -> None:
            last = state.history[-1].map50 if state.history else 0.0
            progress.update(task, completed=epoch * steps + k + 1,
                            note=f"epoch {epoch + 1}/{epochs} loss {loss:.3f} mAP@0.5 {last:.3f}")

        def save(s: State) -> None:
            buf = io.BytesIO()
            torch.save(s.checkpoint(config), buf)
            write_atomically(out, {"checkpoint.pt": buf.getvalue(), "train.json": train_json(s, config, source, False)})
            e = s.history[-1]
            progress.console.print(f"epoch {e.epoch}/{epochs}: loss {e.loss:.4f}, mAP@0.5 {e.map50:.3f}, "
                                   f"{e.seconds / 60:.1f} min")

        state = train_loop(state, config, train_set, val_set, step, save, spent=made)
    if state.best is not None:
        state.net.load_state_dict(state.best)
    model = onnx_bytes(state.net, cat.names, config.size)
    _check_model(model, cat, catalog, out)
    write_atomically(out, {"model.onnx": model, "train.json": train_json(state, config, source, True),
                           "train.png": plot(state)})
    typer.echo(f"{cat.product}: trained {len(state.history)} epochs in {state.seconds / 60:.1f} min "
               f"({len(train_set)} training images, {len(val_set)} validation), best mAP@0.5 "
               f"{state.best_map:.3f}; wrote model.onnx, train.json, train.png to {out}"
               + (f" ({state.stopped})" if state.stopped else ""))


def _check_model(model: bytes, cat: Catalog, catalog: Path, out: Path) -> None:
    """Read the exported model back through the onnx detector, before it is written where it is used."""
    import tempfile

    from ..detect import DetectorInput
    from ..detect.onnx import create

    with tempfile.TemporaryDirectory(prefix=".atsg-train-", dir=out.parent if out.parent.exists() else None) as tmp:
        path = Path(tmp) / "model.onnx"
        path.write_bytes(model)
        create(DetectorInput(cat, catalog, model=path))
