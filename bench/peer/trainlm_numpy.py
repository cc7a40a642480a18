#!/usr/bin/env python3
"""The peer : MATLAB trainlm as a vectorised numpy (BLAS) program,
on the regression roadprof trains for the paper's NARX (29-6-6-4 tanh:
accelerations at delays 0:2, true profiles fed back at 1:2, open loop,
inputs and outputs min-max scaled to [-1, 1]), from a roadprof run file.

    python3 bench/peer/trainlm_numpy.py RUN.csv EPOCHS

prints the LM epochs per second of wall time. bench/peer/run.sh runs it and
`roadprof train` on the same file, one after the other.
"""
import sys
import time

import numpy as np


def regressors(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    names = lines[0].strip().split(",")
    data = np.loadtxt(lines[1:], delimiter=",")
    acc = data[:, [names.index(c) for c in
                   ["acc_fl", "acc_fr", "acc_rl", "acc_rr", "acc_bounce", "acc_pitch", "acc_roll"]]]
    road = data[:, [names.index(c) for c in ["road_fl", "road_fr", "road_rl", "road_rr"]]]
    scale = lambda a: 2 * (a - a.min(0)) / (a.max(0) - a.min(0)) - 1
    u, y = scale(acc), scale(road)
    t = np.arange(2, len(u))
    z = np.hstack([u[t], u[t - 1], u[t - 2], y[t - 1], y[t - 2]])  # 29 inputs
    return z, y[t]


def unpack(w, sizes):
    layers, k = [], 0
    for n_in, n_out in zip(sizes[:-1], sizes[1:]):
        W = w[k:k + n_in * n_out].reshape(n_out, n_in)
        k += n_in * n_out
        b = w[k:k + n_out]
        k += n_out
        layers.append((W, b))
    return layers


def forward(w, sizes, z):
    acts = [z]
    a = z
    layers = unpack(w, sizes)
    for i, (W, b) in enumerate(layers):
        a = a @ W.T + b
        if i < len(layers) - 1:
            a = np.tanh(a)
        acts.append(a)
    return acts


def jacobian(w, sizes, z, acts):
    """J [(m * ny) x p] of the outputs by backpropagation, vectorised over samples."""
    layers = unpack(w, sizes)
    m, ny = z.shape[0], sizes[-1]
    blocks = [None] * len(layers)
    # delta[l]: d output_j / d pre-activation of layer l, shape (m, ny, n_l)
    delta = np.broadcast_to(np.eye(ny), (m, ny, ny))
    for l in range(len(layers) - 1, -1, -1):
        W, _ = layers[l]
        a_in = acts[l]
        dW = delta[:, :, :, None] * a_in[:, None, None, :]  # (m, ny, n_out, n_in)
        blocks[l] = np.concatenate([dW.reshape(m, ny, -1), delta], axis=2)
        if l > 0:
            delta = (delta @ W) * (1 - acts[l] ** 2)[:, None, :]
    return np.concatenate(blocks, axis=2).reshape(m * ny, -1)


def main():
    z, t = regressors(sys.argv[1])
    # roadprof trains on the first 70 % (contiguous blocks 70/15/15): the same rows here.
    n = int(0.7 * len(z))
    z, t = z[:n], t[:n]
    epochs = int(sys.argv[2])
    sizes = [z.shape[1], 6, 6, t.shape[1]]
    rng = np.random.default_rng(1)
    p = sum(a * b + b for a, b in zip(sizes[:-1], sizes[1:]))
    w = rng.uniform(-0.5, 0.5, p)
    mu = 1e-3
    e = (forward(w, sizes, z)[-1] - t).ravel()
    start = time.perf_counter()
    for _ in range(epochs):
        acts = forward(w, sizes, z)
        J = jacobian(w, sizes, z, acts)
        JtJ, g = J.T @ J, J.T @ e
        E = e @ e
        while True:
            step = np.linalg.solve(JtJ + mu * np.eye(p), g)
            e_new = (forward(w - step, sizes, z)[-1] - t).ravel()
            if e_new @ e_new < E or mu > 1e10:
                w, e, mu = w - step, e_new, mu * 0.1
                break
            mu *= 10
    wall = time.perf_counter() - start
    print(f"numpy trainlm: {epochs} epochs on {z.shape[0]} samples x {t.shape[1]} outputs, "
          f"{p} weights: {wall:.2f} s, {epochs / wall:.2f} epochs/s, mse {e @ e / e.size:.4g}")


if __name__ == "__main__":
    main()
