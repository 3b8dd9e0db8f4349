"""The training loop: CenterNet's focal loss on the heatmaps, L1 on the log side distances, AdamW with
a warm-up and a cosine decay, mAP@0.5 on the validation images after every epoch.

Pure but for the clock: samples and a :class:`Config` in, a :class:`State` (weights, optimiser,
history) out; the caller saves checkpoints (``save``) and reports progress (``step``). Determinism:
the same seed gives the same batches and the same initial weights, so the same weights after each
epoch (on one machine, with the same number of threads). The time budget may end an epoch early;
then the learning rate decays by the time spent as well, and the run is no longer reproducible.
"""

from __future__ import annotations

import math
import random
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor

from ..detect.yolo import V8, Letterbox, decode
from .metrics import Found, Truth, mean_ap
from .net import STRIDE, Exported, Net
from .samples import Sample
from .targets import fit, targets


@dataclass(frozen=True, slots=True)
class Config:
    """What a training run is: input ``size`` (W, H; multiples of 32), the network's ``width``, ``epochs`` of
    ``steps`` batches of ``batch`` images, the peak learning rate, the seed, the time budget (seconds,
    0 = none) and the threads torch may use."""

    classes: tuple[str, ...]
    size: tuple[int, int] = (448, 448)
    width: int = 8
    epochs: int = 60
    steps: int = 40
    batch: int = 8
    lr: float = 3e-3
    seed: int = 0
    budget: float = 0.0
    threads: int = 2
    warmup: int = 60


@dataclass(frozen=True, slots=True)
class Epoch:
    """One epoch's figures: mean training loss, validation mAP@0.5, seconds since the start."""

    epoch: int
    loss: float
    map50: float
    seconds: float
    steps: int


@dataclass
class State:
    """Where a run stands: the network, its optimiser, the epochs done, the best epoch's weights."""

    net: Net
    opt: torch.optim.Optimizer
    history: list[Epoch] = field(default_factory=list)
    best: dict[str, Tensor] | None = None
    best_map: float = -1.0
    seconds: float = 0.0
    stopped: str = ""

    def checkpoint(self, config: Config) -> dict[str, Any]:
        """Return the run as a value ``torch.save`` writes and :func:`resume` reads."""
        return {"net": self.net.state_dict(), "opt": self.opt.state_dict(), "best": self.best,
                "best_map": self.best_map, "seconds": self.seconds,
                "history": [[e.epoch, e.loss, e.map50, e.seconds, e.steps] for e in self.history],
                "classes": list(config.classes), "size": list(config.size), "width": config.width,
                "seed": config.seed}


def start(config: Config) -> State:
    """Return a fresh run: weights drawn from ``config.seed``."""
    torch.manual_seed(config.seed)
    net = Net(len(config.classes), config.width)
    opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=1e-4)
    return State(net, opt)


def resume(config: Config, saved: dict[str, Any]) -> State:
    """Return the run ``saved`` by :meth:`State.checkpoint`; raise ValueError when it was a run of other
    classes, input size or width than ``config``."""
    for key, want in (("classes", list(config.classes)), ("size", list(config.size)), ("width", config.width)):
        if saved.get(key) != want:
            raise ValueError(f"the checkpoint is of another run: its {key} is {saved.get(key)}, not {want}")
    state = start(config)
    state.net.load_state_dict(saved["net"])
    state.opt.load_state_dict(saved["opt"])
    state.best, state.best_map, state.seconds = saved["best"], float(saved["best_map"]), float(saved["seconds"])
    state.history = [Epoch(int(e[0]), float(e[1]), float(e[2]), float(e[3]), int(e[4])) for e in saved["history"]]
    return state


def loss_of(net: Net, x: Tensor, heat: Tensor, sides: Tensor, weight: Tensor) -> Tensor:
    """Return CenterNet's penalty-reduced focal loss (per true centre) plus the side loss."""
    logits, pred = net(x)
    p = torch.sigmoid(logits)
    pos = heat.eq(1.0).to(logits.dtype)
    pos_loss = -F.logsigmoid(logits) * (1 - p) ** 2 * pos
    neg_loss = -F.logsigmoid(-logits) * p ** 2 * (1 - heat) ** 4 * (1 - pos)
    focal = (pos_loss.sum() + neg_loss.sum()) / pos.sum().clamp(min=1.0)
    side = ((pred - sides).abs().sum(1) * weight).sum() / weight.sum().clamp(min=1.0)
    total: Tensor = focal + side
    return total


def batch(samples: Sequence[Sample], config: Config, rng: random.Random) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """Return one augmented batch drawn from ``samples``: inputs, heatmaps, sides, weights."""
    grid = (config.size[0] // STRIDE, config.size[1] // STRIDE)
    xs, hs, ss, ws = [], [], [], []
    for _ in range(config.batch):
        pixels, objects = fit(rng.choice(samples), config.size, rng)
        heat, sides, weight = targets(objects, len(config.classes), grid, STRIDE)
        xs.append(pixels)
        hs.append(heat)
        ss.append(sides)
        ws.append(weight)
    x = torch.from_numpy(np.stack(xs)).expand(-1, 3, -1, -1)
    return x, torch.from_numpy(np.stack(hs)), torch.from_numpy(np.stack(ss)), torch.from_numpy(np.stack(ws))


def predict(net: Net, samples: Sequence[Sample], config: Config,
            floor: float = 0.05) -> tuple[list[list[Found]], list[list[Truth]]]:
    """Return what the network finds in each sample (fitted as at run time, decoded as the onnx detector
    decodes) and the true objects, both in input pixels."""
    exported = Exported(net).eval()
    found: list[list[Found]] = []
    truth: list[list[Truth]] = []
    w, h = config.size
    identity = Letterbox(1.0, 0.0, 0.0, w, h)
    with torch.no_grad():
        for s in samples:
            pixels, objects = fit(s, config.size, None)
            out = exported(torch.from_numpy(pixels[None]).expand(-1, 3, -1, -1)).numpy()
            found.append(list(decode(out, V8, len(config.classes), identity, threshold=floor)))
            truth.append(objects)
    return found, truth


def _lr(config: Config, step: int, total: int, elapsed: float) -> float:
    if step < config.warmup:
        return config.lr * (step + 1) / config.warmup
    done = (step - config.warmup) / max(1, total - config.warmup)
    if config.budget > 0:
        done = max(done, elapsed / config.budget)
    return config.lr * 0.5 * (1 + math.cos(math.pi * min(1.0, done)))


def train(state: State, config: Config, train_set: Sequence[Sample], val_set: Sequence[Sample],
          step: Callable[[int, int, float], None] | None = None,
          save: Callable[[State], None] | None = None, spent: float = 0.0) -> State:
    """Train ``state`` on ``train_set`` up to ``config.epochs`` epochs (or the time budget, counting
    ``spent`` seconds already used, e.g. making the data); evaluate on ``val_set`` after each epoch.

    Returns the state, its ``best`` weights those of the epoch with the best validation mAP;
    ``step(epoch, batch, loss)`` is called after each batch and ``save(state)`` after each epoch."""
    torch.set_num_threads(config.threads)
    total = config.epochs * config.steps
    clock = time.monotonic() - max(spent, state.seconds)
    for epoch in range(len(state.history), config.epochs):
        rng = random.Random(config.seed * 100_003 + epoch)
        state.net.train()
        losses = []
        for k in range(config.steps):
            lr = _lr(config, epoch * config.steps + k, total, time.monotonic() - clock)
            for g in state.opt.param_groups:
                g["lr"] = lr
            x, heat, sides, weight = batch(train_set, config, rng)
            loss = loss_of(state.net, x, heat, sides, weight)
            state.opt.zero_grad()
            loss.backward()  # type: ignore[no-untyped-call]
            state.opt.step()
            losses.append(loss.item())
            if step is not None:
                step(epoch, k, losses[-1])
            if config.budget > 0 and time.monotonic() - clock >= config.budget:
                state.stopped = f"the time budget ({config.budget / 60:g} min) ended epoch {epoch + 1} at batch {k + 1}"
                break
        state.net.eval()
        found, truth = predict(state.net, val_set, config)
        score = mean_ap(found, truth, len(config.classes))
        state.seconds = time.monotonic() - clock
        state.history.append(Epoch(epoch + 1, float(np.mean(losses)), score, state.seconds, len(losses)))
        if score > state.best_map:
            state.best_map = score
            state.best = {k: v.clone() for k, v in state.net.state_dict().items()}
        if save is not None:
            save(state)
        if state.stopped:
            break
    return state
