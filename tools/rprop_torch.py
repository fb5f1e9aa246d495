#!/usr/bin/env python3
"""Golden traces from PyTorch's torch.optim.Rprop (textbook iRprop-) for rprop-mlp.

torch.optim.Rprop is iRprop- [Igel2000]: after a sign change of the slope the step shrinks by
eta-, the weight does not move and the slope is forgotten; a zero product leaves the step as it
is; steps are clamped to [step_min, step_max] and start at lr. This script trains the same
networks as rprop-mlp (tanh(s*net) units, FANN weight order: per neuron its incoming weights then
its bias; optional linear output layer) on stored data from stored initial weights, full batch,
in float64, on the plain MSE (mean over samples and outputs), and writes the MSE before every
update and the final weights to tests/fixtures/rprop_torch.json. `cargo test` reads the fixture
and needs no PyTorch.

    pip install torch
    python3 tools/rprop_torch.py
"""

import json
import pathlib
import random

import torch

ROOT = pathlib.Path(__file__).resolve().parent.parent
torch.set_default_dtype(torch.float64)


def n_weights(layers):
    return sum((a + 1) * b for a, b in zip(layers, layers[1:]))


def forward(layers, w, x, steepness, linear_output):
    """x: samples x inputs. w: flat FANN-ordered weights."""
    a, k = x, 0
    for li, (n_in, n_out) in enumerate(zip(layers, layers[1:])):
        block = w[k:k + (n_in + 1) * n_out].reshape(n_out, n_in + 1)
        k += (n_in + 1) * n_out
        net = a @ block[:, :n_in].T + block[:, n_in]
        last = li == len(layers) - 2
        a = net if (last and linear_output) else torch.tanh(steepness * net)
    return a


def run(name, layers, inputs, targets, weights, epochs, lr, etas, step_sizes,
        steepness=0.5, linear_output=False):
    x = torch.tensor(inputs)
    t = torch.tensor(targets)
    w = torch.tensor(weights, requires_grad=True)
    opt = torch.optim.Rprop([w], lr=lr, etas=etas, step_sizes=step_sizes)
    mse = []
    for _ in range(epochs):
        opt.zero_grad()
        loss = torch.mean((forward(layers, w, x, steepness, linear_output) - t) ** 2)
        loss.backward()
        mse.append(loss.item())
        opt.step()
    return {"name": name, "layers": layers, "steepness": steepness,
            "linear_output": linear_output, "inputs": inputs, "targets": targets,
            "initial_weights": weights, "epochs": epochs, "lr": lr, "etas": list(etas),
            "step_sizes": list(step_sizes), "mse": mse,
            "final_weights": w.detach().tolist()}


def main():
    rng = random.Random(20261213)
    u = lambda a: rng.uniform(-a, a)
    cases = []
    # The paper's 2-5-2 correction network on 17 samples, FANN-like defaults.
    layers = [2, 5, 2]
    xs = [[u(0.9), u(0.9)] for _ in range(17)]
    ts = [[0.8 * x[0] + 0.1 * x[1] ** 2, 0.7 * x[1] - 0.2 * x[0] * x[1]] for x in xs]
    cases.append(run("paper_2_5_2", layers, xs, ts, [u(0.1) for _ in range(n_weights(layers))],
                     500, 0.1, (0.5, 1.2), (1e-6, 50.0)))
    # Two hidden layers, linear output, other step settings.
    layers = [3, 8, 8, 2]
    xs = [[u(1.0), u(1.0), u(1.0)] for _ in range(40)]
    ts = [[x[0] * x[1] + x[2], abs(x[0]) - 0.5 * x[2]] for x in xs]
    cases.append(run("deep_linear_3_8_8_2", layers, xs, ts,
                     [u(0.5) for _ in range(n_weights(layers))], 300, 0.05, (0.4, 1.3),
                     (1e-4, 1.0), steepness=1.0, linear_output=True))
    out = {"source": f"torch {torch.__version__}, torch.optim.Rprop, float64 (tools/rprop_torch.py)",
           "cases": cases}
    path = ROOT / "tests/fixtures/rprop_torch.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print("wrote", path, [(c["name"], c["mse"][0], c["mse"][-1]) for c in cases])


if __name__ == "__main__":
    main()
