#!/usr/bin/env python3
"""Time per full-batch RPROP epoch in PyTorch (single thread), for rprop-mlp's speed comparison:
(a) 2-5-2 on 17 samples, (b) 2-32-32-2 on 2000 samples; tanh(0.5 net) units, tanh outputs,
torch.optim.Rprop, float64 and float32. Same shapes as `cargo bench --bench rprop_mlp`.

    pip install torch
    python3 tools/rprop_torch_bench.py
"""

import random
import time

import torch

torch.set_num_threads(1)


def make(layers, n, dtype, seed=1):
    g = torch.Generator().manual_seed(seed)
    x = torch.rand(n, layers[0], generator=g, dtype=dtype) * 1.8 - 0.9
    t = torch.rand(n, layers[-1], generator=g, dtype=dtype) * 1.8 - 0.9
    params = []
    for a, b in zip(layers, layers[1:]):
        params.append((torch.rand(b, a, generator=g, dtype=dtype) * 0.2 - 0.1).requires_grad_())
        params.append((torch.rand(b, generator=g, dtype=dtype) * 0.2 - 0.1).requires_grad_())
    return x, t, params


def epoch_time(layers, n, dtype, epochs):
    x, t, params = make(layers, n, dtype)
    opt = torch.optim.Rprop(params, lr=0.1)

    def epoch():
        opt.zero_grad()
        a = x
        for k in range(0, len(params), 2):
            a = torch.tanh(0.5 * (a @ params[k].T + params[k + 1]))
        loss = torch.mean((a - t) ** 2)
        loss.backward()
        opt.step()

    for _ in range(min(epochs, 50)):
        epoch()
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(epochs):
            epoch()
        best = min(best, (time.perf_counter() - t0) / epochs)
    return best


def main():
    print(f"torch {torch.__version__}, {torch.get_num_threads()} thread")
    for name, layers, n, epochs in [("2-5-2, 17 samples", [2, 5, 2], 17, 2000),
                                    ("2-32-32-2, 2000 samples", [2, 32, 32, 2], 2000, 100)]:
        for dtype in (torch.float64, torch.float32):
            s = epoch_time(layers, n, dtype, epochs)
            print(f"{name:<26} {str(dtype):<14} {s * 1e6:10.1f} us per epoch")


if __name__ == "__main__":
    main()
