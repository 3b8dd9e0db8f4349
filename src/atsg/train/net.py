"""The detector: a CenterNet-style single-stage network on a small convolutional backbone (PyTorch).

    backbone   five stages of 3x3 conv + BN + ReLU, each halving the image (strides 2 .. 32)
    neck       a top-down feature pyramid folding strides 32 and 16 into stride 8 (:data:`STRIDE`)
    heads      per class a centre heatmap (sigmoid), and per cell the distances to the object's
               four sides (log, in strides)

Trained from scratch (no pretrained weights). :class:`Exported` wraps a trained network into the
YOLOv8 output layout ``(1, 4 + classes, cells)`` (centre x, y, width, height in input pixels, then
the class scores, zero off the heatmap's local peaks), which :mod:`atsg.detect.onnx` reads as it
reads any YOLOv8 export.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor, nn

STRIDE = 8
PRIOR = 0.05  # the heatmap's starting probability: most cells hold no part


def _block(cin: int, cout: int, stride: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class Net(nn.Module):
    """The network; ``width`` is the first stage's channels (later stages have 2, 4, 6, 8 times it)."""

    def __init__(self, classes: int, width: int = 16) -> None:
        super().__init__()
        c = width
        self.classes = classes
        self.s1 = _block(3, c, 2)
        self.s2 = nn.Sequential(_block(c, 2 * c, 2), _block(2 * c, 2 * c, 1))
        self.s3 = nn.Sequential(_block(2 * c, 4 * c, 2), _block(4 * c, 4 * c, 1))
        self.s4 = nn.Sequential(_block(4 * c, 6 * c, 2), _block(6 * c, 6 * c, 1), _block(6 * c, 6 * c, 1))
        self.s5 = nn.Sequential(_block(6 * c, 8 * c, 2), _block(8 * c, 8 * c, 1), _block(8 * c, 8 * c, 1))
        self.lat5 = nn.Conv2d(8 * c, 4 * c, 1)
        self.lat4 = nn.Conv2d(6 * c, 4 * c, 1)
        self.lat3 = nn.Conv2d(4 * c, 4 * c, 1)
        self.head = nn.Sequential(_block(4 * c, 4 * c, 1), _block(4 * c, 4 * c, 1))
        self.heat = nn.Conv2d(4 * c, classes, 1)
        self.sides = nn.Conv2d(4 * c, 4, 1)
        assert self.heat.bias is not None and self.sides.bias is not None
        nn.init.constant_(self.heat.bias, -math.log((1 - PRIOR) / PRIOR))
        nn.init.normal_(self.sides.weight, std=0.01)
        nn.init.constant_(self.sides.bias, 1.0)

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor]:
        """Return (heatmap logits ``B x classes x h x w``, log side distances ``B x 4 x h x w``) at stride 8."""
        x3 = self.s3(self.s2(self.s1(x)))
        x4 = self.s4(x3)
        x5 = self.s5(x4)
        p = self.lat5(x5)
        p = self.lat4(x4) + F.interpolate(p, scale_factor=2.0, mode="nearest")
        p = self.lat3(x3) + F.interpolate(p, scale_factor=2.0, mode="nearest")
        f = self.head(p)
        return self.heat(f), self.sides(f)


def boxes_and_scores(net: Net, x: Tensor) -> tuple[Tensor, Tensor]:
    """Return (``B x 4 x cells`` centre-x, centre-y, width, height in input pixels, ``B x classes x
    cells`` scores kept only at the heatmap's 3x3 local peaks) for the input batch ``x``."""
    logits, sides = net(x)
    heat = torch.sigmoid(logits)
    peaks = heat * (F.max_pool2d(heat, 3, 1, 1) == heat).to(heat.dtype)
    _, _, h, w = heat.shape
    ys = (torch.arange(h, dtype=heat.dtype) + 0.5) * STRIDE
    xs = (torch.arange(w, dtype=heat.dtype) + 0.5) * STRIDE
    gy = ys.view(1, h, 1).expand(1, h, w)
    gx = xs.view(1, 1, w).expand(1, h, w)
    d = torch.exp(sides.clamp(max=8.0)) * STRIDE
    x1, y1, x2, y2 = gx - d[:, 0], gy - d[:, 1], gx + d[:, 2], gy + d[:, 3]
    box = torch.stack([(x1 + x2) / 2, (y1 + y2) / 2, x2 - x1, y2 - y1], dim=1)
    b = x.shape[0]
    return box.reshape(b, 4, h * w), peaks.reshape(b, net.classes, h * w)


class Exported(nn.Module):
    """A trained :class:`Net` with the YOLOv8 output: ``(1, 4 + classes, cells)``."""

    def __init__(self, net: Net) -> None:
        super().__init__()
        self.net = net

    def forward(self, x: Tensor) -> Tensor:
        box, scores = boxes_and_scores(self.net, x)
        return torch.cat([box, scores], dim=1)
