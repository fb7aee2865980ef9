"""Where a training step of the segmenter spends its time on this CPU.

One step as ``train_seg`` takes it (``SegNet`` forward in the precision this CPU trains in,
the loss, backward and AdamW) on a random batch of the training's shape: 16 crops of
224 x 224, channels-last, the training's two threads. It prints the median of
``--steps`` steps timed alone, then each kind of operator's share of as many steps
profiled: convolutions forward and backward, batch norm, the head's 1 x 1 convolution and
its sub-pixel shuffle, and the rest (its largest named). The batch itself (cut
from the renders, about 17 ms) is not part of it. Whether to buy a shorter step with a
change of the network, and which part of it, starts here.

Run:  python bench/segmenter_step.py [--steps 20] [--width 16] [-o step.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

GROUPS = {  # operator name -> group; anything else is "other"
    "aten::convolution_backward": "convolution backward",
    "aten::mkldnn_convolution": "convolution forward",
    "aten::native_batch_norm": "batch norm",
    "aten::native_batch_norm_backward": "batch norm",
    "aten::pixel_shuffle": "sub-pixel shuffle (and its backward)",
    "aten::pixel_unshuffle": "sub-pixel shuffle (and its backward)",
}


HEAD = "the head's 1 x 1 convolution (forward and backward)"


def _group(event, head: list[int]) -> str:
    """The group of a profiled operator; a convolution whose weight is the head's is its own."""
    if "convolution" in event.key and head in event.input_shapes:
        return HEAD
    return GROUPS.get(event.key, "other")


def main() -> None:
    from lesample.cli import count

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=count(1), default=20,
                    help="steps timed, then as many profiled (after 5 of warm-up)")
    ap.add_argument("--width", type=count(1), default=16, help="the segmenter's finest channels")
    ap.add_argument("-o", "--output", help="also write the figures as JSON here")
    args = ap.parse_args()

    from lesample.fileio import check_output, write_text

    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        check_output(args.output)  # before the work, not after
    import torch
    from torch.profiler import ProfilerActivity, profile

    from lesample.detector import train as training
    from lesample.detector.segnet import BF16, FLOAT32, IN_CHANNELS, SegNet, native_bf16
    from lesample.detector.train_seg import THREADS, train_step

    cfg = training.TrainConfig()
    torch.set_num_threads(THREADS)
    torch.manual_seed(0)
    bf16 = native_bf16()
    net = SegNet(args.width, outputs=4, scale=cfg.seg_scale).to(memory_format=torch.channels_last)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.seg_lr)
    b, c, k = cfg.seg_batch, cfg.seg_crop, cfg.seg_scale
    x = torch.randn(b, c, c, IN_CHANNELS).permute(0, 3, 1, 2)  # channels-last, as _batch gives
    y = torch.rand(b, 5, c // k, c // k)

    def step() -> float:
        tick = time.perf_counter()
        train_step(net, opt, x, y, bf16)
        return time.perf_counter() - tick

    for _ in range(5):
        step()
    times = [step() for _ in range(args.steps)]  # timed without the profiler's overhead
    with profile(activities=[ProfilerActivity.CPU], record_shapes=True) as prof:
        for _ in range(args.steps):
            step()
    head = list(net.head.weight.shape)
    shares: dict[str, float] = {}
    others: dict[str, float] = {}
    for event in prof.key_averages(group_by_input_shape=True):
        group = _group(event, head)
        shares[group] = shares.get(group, 0.0) + event.self_cpu_time_total
        if group == "other":
            others[event.key] = others.get(event.key, 0.0) + event.self_cpu_time_total
    total = sum(shares.values())
    largest = sorted(others.items(), key=lambda kv: -kv[1])[:4]
    result = {
        "command": "python bench/segmenter_step.py " + " ".join(
            f"--{k} {v}" for k, v in (("steps", args.steps), ("width", args.width))),
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs",
        "torch": str(torch.__version__),
        "precision": BF16 if bf16 else FLOAT32, "threads": THREADS,
        "batch": [b, IN_CHANNELS, c, c], "width": args.width,
        "step_ms_median": round(1000 * statistics.median(times), 1),
        "step_ms_min": round(1000 * min(times), 1),
        "shares_of_profiled_time": {g: round(v / total, 3)
                                    for g, v in sorted(shares.items(), key=lambda kv: -kv[1])},
        "largest_other": {name: round(v / total, 3) for name, v in largest},
    }
    print(f"{result['precision']}, {THREADS} threads, batch {b} x {c} x {c}, width {args.width}: "
          f"a step {result['step_ms_median']} ms median ({result['step_ms_min']} min, "
          f"{args.steps} steps; then {args.steps} more profiled)")
    for group, share in result["shares_of_profiled_time"].items():
        print(f"  {group:52s} {100 * share:5.1f} %")
    print("  of the other: " + ", ".join(f"{name} {100 * share:.1f} %"
                                         for name, share in result["largest_other"].items()))
    if args.output:
        write_text(args.output, json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    from lesample.cli import script

    script(main)
