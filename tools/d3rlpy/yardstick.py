"""An outside yardstick: d3rlpy's DiscreteCQL trained on the same relabelled, mirrored transitions as our SAC,
exported as a jellymission policy file (its greedy Q action), so `jellymission evaluate` runs it like ours.

    PYTHONPATH=. .venv-d3rlpy/bin/python tools/d3rlpy/yardstick.py DATASET.h5 --state force15 \
        --sensor pressure_skin --steps 50000 --out d3rlpy-cql.pt [augmentation and reward flags of `train`]

Same network shape as ours (two hidden layers of 128 with LayerNorm; d3rlpy puts ReLU before the norm),
learning rate 1e-4, batch 256, gamma 0.99 unless --gamma, CQL weight 1 (d3rlpy's default), observations
normalised with the statistics stored in the file. The augmentation and reward flags are `jellymission
train`'s, so the yardstick sees the transitions our SAC sees. d3rlpy sees each logged action only: the 'free' transitions (the
action could not matter) are not credited to every action as our SAC does.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from jellymission.learning import augment, dataset
from jellymission.learning.policies import save_network
from jellymission.learning.sac import Normaliser
from jellymission.swimmer.state import RewardConstants


def mdp_arrays(segs):
    """Episode arrays in d3rlpy's layout: a segment that reached its target ends terminal; one cut off
    (end of data) gets its last next-state appended as a final observation marked timeout."""
    obs, act, rew, term, tout = [], [], [], [], []
    for t in segs:
        n = len(t)
        obs.append(t.s)
        act.append(t.a)
        rew.append(t.r)
        term.append(t.done.astype(float))
        tout.append(np.zeros(n))
        if not t.done[-1]:
            obs.append(t.s2[-1:])
            act.append([0])
            rew.append([0.0])
            term.append([0.0])
            tout.append([1.0])
    return (np.concatenate(obs), np.concatenate(act), np.concatenate(rew), np.concatenate(term),
            np.concatenate(tout))


def main() -> None:
    import d3rlpy
    import torch

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset", type=Path)
    p.add_argument("--state", default="force15", choices=["force15", "baseline12"])
    p.add_argument("--sensor", default="pressure_skin", choices=["lagrangian", "pressure_skin"])
    p.add_argument("--relabels", type=int, default=10)
    p.add_argument("--relabel-width", type=float, default=augment.RELABEL_HALF_WIDTH)
    p.add_argument("--rotate", action="store_true")
    p.add_argument("--pilot-radius", type=float, default=None)
    p.add_argument("--done-distance", type=float, default=RewardConstants().done_distance)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--steps", type=int, default=50_000)
    p.add_argument("--cql", type=float, default=1.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()

    torch.set_num_threads(1)
    d3rlpy.seed(args.seed)
    data = dataset.load(args.dataset)
    aug = augment.Augmentation(relabels=args.relabels, half_width=args.relabel_width, rotate=args.rotate,
                               pilot_radius=args.pilot_radius, seed=args.seed)
    reward = RewardConstants(done_distance=args.done_distance)
    segs = [s for s in augment.segments([e.rows for e in data.episodes], args.state, args.sensor, aug, reward) if len(s)]
    obs, act, rew, term, tout = mdp_arrays(segs)
    norm = Normaliser.fit(np.concatenate([s.s for s in segs]))
    mdp = d3rlpy.dataset.MDPDataset(norm(obs).astype(np.float32), act.astype(np.int64)[:, None], rew.astype(np.float32),
                                    term.astype(np.float32), tout.astype(np.float32),
                                    action_space=d3rlpy.constants.ActionSpace.DISCRETE, action_size=4)
    encoder = d3rlpy.models.VectorEncoderFactory(hidden_units=[128, 128], use_layer_norm=True)
    algo = d3rlpy.algos.DiscreteCQLConfig(learning_rate=1e-4, batch_size=256, gamma=args.gamma, alpha=args.cql,
                                          encoder_factory=encoder).create(device="cpu:0")
    started = time.perf_counter()
    algo.fit(mdp, n_steps=args.steps, n_steps_per_epoch=min(args.steps, 5000), show_progress=False,
             save_interval=10**9, logger_adapter=d3rlpy.logging.NoopAdapterFactory())
    seconds = time.perf_counter() - started
    q = algo.impl.modules.q_funcs[0]
    weights = {}
    for k, v in q.state_dict().items():  # _encoder._layers.{0,2,3,5}.* then _fc.*: our mlp(norm_after_activation)
        weights[k.replace("_encoder._layers.", "").replace("_fc.", "6.")] = v
    card = {"algorithm": "d3rlpy DiscreteCQL", "d3rlpy": d3rlpy.__version__, "steps": args.steps, "cql": args.cql,
            "seed": args.seed, "relabels": args.relabels,
            "augmentation": dataclasses.asdict(aug), "reward": dataclasses.asdict(reward), "gamma": args.gamma,
            "transitions": int(sum(len(s) for s in segs)),
            "train_seconds": round(seconds, 1), "dataset": args.dataset.name}
    save_network(args.out, weights, args.state, args.sensor, norm.mean, norm.std, 128, {"card": json.dumps(card)},
                 norm_after_activation=True)
    from jellymission.learning.policies import load_policy

    ours = load_policy(args.out).network  # the exported network must act exactly as d3rlpy's greedy policy
    probe = norm(obs[:512]).astype(np.float32)
    with torch.no_grad():
        assert np.array_equal(ours(torch.as_tensor(probe)).argmax(1).numpy(), algo.predict(probe)), "export differs"
    args.out.with_suffix(".json").write_text(json.dumps(card, indent=1))
    print(json.dumps(card))


if __name__ == "__main__":
    main()
