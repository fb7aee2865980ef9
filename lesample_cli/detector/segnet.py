"""The segmenter's network, ``SegNet``: a small plain-torch encoder-decoder over the image at
full resolution, each 2 x 2 block of pixels folded into channels (space to depth) so that its
layers run at half resolution but see every pixel; and the precision it trains and runs in.

Its input (``net_input``) is RGB and, when there is depth, the height above the table, a
channel saying that depth is present and the height's steps (``heights``); without depth
those are zero, so one network serves RGB-D and RGB. Its output maps, and how they become
instances, are ``segment``'s.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from lesample.detector.heights import height_channel, height_steps

# R, G, B, height above the table (decimetres), depth present, the height's steps
# (``height_steps``); networks trained before 2026-12-16 have the first five
IN_CHANNELS = 6
FOLD = 2  # the network folds each FOLD x FOLD block of the image into channels
SCALE_OUT = 2  # image pixels per output pixel of a network trained now (4 until 2026-12-15)
INPUT = "full-fold2"  # the input's layout, recorded with the weights (was half-resolution)
SCALES = (4, 2)  # the output scales a SegNet can have: 4 for the networks trained before


def _conv(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return _bn_relu(nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False))


def _bn_relu(conv: nn.Conv2d) -> nn.Sequential:
    return nn.Sequential(conv, nn.BatchNorm2d(conv.out_channels), nn.ReLU(inplace=True))


def fold(x: torch.Tensor) -> torch.Tensor:
    """(N, C, H, W) -> (N, C * 4, H / 2, W / 2): each 2 x 2 block of pixels into channels, in
    ``pixel_unshuffle``'s order (channel c * 4 + 2 * row + column): what ``FoldedConv``'s
    weights are over."""
    n, c, h, w = x.shape
    return x.reshape(n, c, h // FOLD, FOLD, w // FOLD, FOLD).permute(0, 1, 3, 5, 2, 4) \
        .reshape(n, c * FOLD * FOLD, h // FOLD, w // FOLD)


class FoldedConv(nn.Conv2d):
    """A 3 x 3 stride-2 convolution over ``fold(x)``, computed on ``x`` itself as the equal
    6 x 6 stride-4 convolution (folded row 2i + a - 1 holds image rows 4i - 2 + 2a + dy), its
    weights rearranged on the fly: the same parameters and function without the fold's
    strided copy of the image, which took a quarter of a network pass and more of a training
    step."""

    def __init__(self, cin: int, cout: int):
        super().__init__(cin * FOLD ** 2, cout, 3, stride=2, padding=1, bias=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out, k = self.out_channels, FOLD
        weight = self.weight.reshape(out, -1, k, k, 3, 3).permute(0, 1, 4, 2, 5, 3) \
            .reshape(out, -1, 3 * k, 3 * k)  # (out, c, 2a + dy, 2b + dx)
        return nn.functional.conv2d(x, weight, self.bias, stride=2 * k, padding=k)


class SegNet(nn.Module):
    """Input (N, inputs, H, W) (``net_input``), the image at full resolution, H and W
    multiples of 16; output (N, outputs, H/scale, W/scale) logits: object, core, the two
    votes and, beyond 4 outputs, one class map per catalogue class (which class the item at
    the pixel is: the strip of a red box under a brown one is red, wherever its core is).
    Each 2 x 2 block of pixels is seen as 4 x inputs channels (``FoldedConv``: a 1-pixel seam
    between two items is still there, where an average would blur it), then an encoder to
    1/16 of the image and a light top-down path back to 1/4 (feature-pyramid style: the
    coarse features upsampled and added to a 1x1 projection of the finer ones).
    At ``scale`` 2 the head gives each 1/4 pixel's four 1/2 pixels from its features (a
    sub-pixel convolution, Shi et al., 2016): the strip of a box that shows under the one on
    top, a few image pixels high, gets output pixels of its own at almost no cost."""

    def __init__(self, width: int = 12, outputs: int = 4, scale: int = SCALE_OUT,
                 inputs: int = IN_CHANNELS):
        super().__init__()
        if scale not in SCALES:  # 2, or 4: the networks trained before, still read
            raise ValueError(f"output scale {scale}: expected one of {SCALES}")
        if inputs not in (5, IN_CHANNELS):  # 5: without the height's steps (before 2026-12-16)
            raise ValueError(f"{inputs} input channels: expected 5 or {IN_CHANNELS}")
        w = self.width = width
        # 2: object, core (weights of before 2026-12-15); 4: and votes; more: and class maps
        self.outputs = outputs
        self.scale = scale
        self.inputs = inputs
        self.stem = nn.Sequential(_bn_relu(FoldedConv(inputs, w)), _conv(w, w))  # 1/4
        self.down1 = nn.Sequential(_conv(w, 2 * w, 2), _conv(2 * w, 2 * w))  # 1/8
        self.down2 = nn.Sequential(_conv(2 * w, 4 * w, 2), _conv(4 * w, 4 * w))  # 1/16
        self.top2 = nn.Conv2d(4 * w, 2 * w, 1)
        self.fuse1 = _conv(2 * w, 2 * w)
        self.top1 = nn.Conv2d(2 * w, w, 1)
        self.fuse0 = _conv(w, w)
        self.head = nn.Conv2d(w, outputs * (4 // scale) ** 2, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        up = nn.functional.interpolate
        s0 = self.stem(x)
        s1 = self.down1(s0)
        s2 = self.down2(s1)
        f1 = self.fuse1(s1 + up(self.top2(s2), scale_factor=2, mode="nearest"))
        f0 = self.fuse0(s0 + up(self.top1(f1), scale_factor=2, mode="nearest"))
        out = self.head(f0)
        return out if self.scale == 4 else nn.functional.pixel_shuffle(out, 4 // self.scale)


def for_inference(net: SegNet) -> SegNet:
    """A copy of a trained ``net`` with each batch norm folded into its convolution: the
    same function, fewer passes over the activations."""
    from copy import deepcopy

    from torch.nn.utils.fusion import fuse_conv_bn_eval

    fast = deepcopy(net).eval()
    for block in fast.modules():
        if isinstance(block, nn.Sequential) and len(block) == 3 \
                and isinstance(block[1], nn.BatchNorm2d):
            block[0] = fuse_conv_bn_eval(block[0], block[1])
            block[1] = nn.Identity()
    return fast


def net_input(rgb: np.ndarray, height: np.ndarray | None,
              channels: int = IN_CHANNELS) -> np.ndarray:
    """(channels, H, W) float32 at full resolution: RGB in [-1, 1], height above the table
    (decimetres, clipped), depth present and (with 6 channels) the height's steps; cropped
    to a multiple of 16 pixels."""
    h, w = rgb.shape[:2]
    h, w = h - h % 16, w - w % 16
    out = np.zeros((channels, h, w), np.float32)
    out[:3] = np.moveaxis(rgb[:h, :w], 2, 0).astype(np.float32) / 127.5 - 1.0
    if height is not None:
        out[3] = height_channel(height[:h, :w])
        out[4] = 1.0
        if channels > 5:
            out[5] = height_steps(out[3])
    return out


BF16, FLOAT32 = "bfloat16 autocast", "float32"  # how a segmenter trained: meta["seg_precision"]


def trained_precision(meta: dict) -> str:
    """The precision weights' segmenter was trained in (weights that do not say: bfloat16,
    as every one before 2026-12-18 was)."""
    return meta.get("seg_precision", BF16)


def native_bf16() -> bool:
    """Whether this CPU does bfloat16 arithmetic natively (AMX or AVX512-BF16). There the
    segmenter trains, and runs, in bfloat16 autocast on channels-last tensors (a training
    step of 16 crops about 39 against 50 ms in float32 here, 2 threads). Elsewhere it uses
    float32, which gives other weights from the same seed."""
    cpu = torch.cpu
    return any(bool(getattr(cpu, probe, lambda: False)())
               for probe in ("_is_amx_tile_supported", "_is_avx512_bf16_supported"))
