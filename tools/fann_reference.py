#!/usr/bin/env python3
"""Golden traces from real FANN 2.2 for rprop-mlp's FANN-compatible mode.

Builds tools/fann_reference.c twice against Debian's libfann-dev, in double precision
(libdoublefann) and in single precision (libfann, fann_type = float), runs FANN_TRAIN_RPROP on
stored data and stored initial weights, and writes the per-epoch MSE (what fann_train_epoch
returns) and the final weights to tests/fixtures/fann_rprop.json (double) and
tests/fixtures/fann_rprop_f32.json (single). `cargo test` reads the fixtures and needs no FANN.

    apt-get install libfann-dev gcc
    python3 tools/fann_reference.py
"""

import json
import pathlib
import random
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent


def build(single=False):
    exe = pathlib.Path(tempfile.gettempdir()) / ("throwkit_fann_reference" + ("_f32" if single else ""))
    flags = ["-DFANN_SINGLE", "-lfann"] if single else ["-ldoublefann"]
    subprocess.run(["gcc", "-O2", "-o", str(exe), str(ROOT / "tools/fann_reference.c")] + flags + ["-lm"],
                   check=True)
    return exe


def run(exe, layers, rows, weights, epochs, steepness=0.5, output="tanh", error_function="tanh"):
    n_in, n_out = layers[0], layers[-1]
    text = f"layers {len(layers)} " + " ".join(map(str, layers)) + "\n"
    text += f"steepness {steepness!r}\n"
    text += f"output {output}\nerrorfunc {error_function}\n"
    text += f"samples {len(rows)}\n" + "\n".join(" ".join(repr(v) for v in r) for r in rows) + "\n"
    text += f"weights {len(weights)}\n" + " ".join(repr(w) for w in weights) + "\n"
    text += f"epochs {epochs}\n"
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout
    mse = [float(l.split()[1]) for l in out.splitlines() if l.startswith("mse ")]
    final = [float(v) for v in out.splitlines()[-1].split()[1:]]
    assert len(mse) == epochs and len(final) == len(weights)
    return {"layers": layers, "steepness": steepness, "output": output, "error_function": error_function,
            "inputs": [r[:n_in] for r in rows], "targets": [r[n_in:] for r in rows],
            "initial_weights": weights, "epochs": epochs, "fann_mse": mse, "final_weights": final}


def n_weights(layers):
    return sum((a + 1) * b for a, b in zip(layers, layers[1:]))


def cases_for(exe):
    cases = []
    # The paper's network: 2-5-2 on 17 samples, 500 epochs, 11 seeds of initial weights.
    rnd = random.Random(2024)
    rows = []
    for _ in range(17):
        x = [rnd.uniform(-1, 1), rnd.uniform(-1, 1)]
        rows.append(x + [0.6 * x[0] + 0.2 * x[1] ** 2 - 0.1, 0.5 * x[1] - 0.3 * x[0] * x[1]])
    for seed in range(11):
        r = random.Random(seed)
        w = [r.uniform(-0.1, 0.1) for _ in range(n_weights([2, 5, 2]))]
        case = run(exe, [2, 5, 2], rows, w, 500)
        case["name"] = f"paper_2_5_2_seed{seed}"
        cases.append(case)
    # XOR 2-3-1 on ±1, FANN's own example problem.
    xor = [[-1, -1, -1], [-1, 1, 1], [1, -1, 1], [1, 1, -1]]
    r = random.Random(99)
    w = [r.uniform(-0.1, 0.1) for _ in range(n_weights([2, 3, 1]))]
    case = run(exe, [2, 3, 1], xor, w, 300)
    case["name"] = "xor_2_3_1"
    cases.append(case)
    # The same with steepness 1 (as FANN's xor_train example sets it).
    case = run(exe, [2, 3, 1], xor, w, 300, steepness=1.0)
    case["name"] = "xor_2_3_1_steepness1"
    cases.append(case)
    # FANN's other settings: linear outputs (steepness 1) and the linear error function, on the
    # paper's network with regression targets beyond ±1 for the linear outputs.
    wide = [r[:2] + [3.0 * r[2], -2.5 * r[3]] for r in rows]
    for seed, (output, errf, data) in enumerate([("linear", "tanh", wide), ("tanh", "linear", rows),
                                                  ("linear", "linear", wide)]):
        r = random.Random(100 + seed)
        w = [r.uniform(-0.1, 0.1) for _ in range(n_weights([2, 5, 2]))]
        case = run(exe, [2, 5, 2], data, w, 300, output=output, error_function=errf)
        case["name"] = f"paper_2_5_2_{output}_output_{errf}_error"
        cases.append(case)
    return cases


def main():
    for single, lib, name in [(False, "libdoublefann", "fann_rprop.json"), (True, "libfann (float)", "fann_rprop_f32.json")]:
        cases = cases_for(build(single))
        out = {"source": f"tools/fann_reference.py with {lib} 2.2.0 (Debian libfann-dev)", "cases": cases}
        path = ROOT / "tests/fixtures" / name
        path.write_text(json.dumps(out, separators=(",", ":")) + "\n")
        print(f"wrote {path.relative_to(ROOT)}: {len(cases)} cases")


if __name__ == "__main__":
    main()
