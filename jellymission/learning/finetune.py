"""Fine-tuning a route policy in the real fluid: episodes of suite missions swum by the policy (its strokes
sampled), their transitions appended to an HDF5 file as each episode ends, and SAC going on in the
period map's world with those transitions mixed into every batch.

One round:
  1. `episodes` missions (courses of the suite's navigate families, seeds from `first_seed`, none of them
     in a split) run in the fluid through the episode loop, on worker processes or a Dask cluster; the
     policy samples its strokes (seeded per episode) and records the route state at each choice;
  2. each episode's transitions (choice to choice, the reward of model_world.period_reward on the route
     of the earlier choice, contact from the bell's own gap to the walls) are appended to OUT.fluid.h5;
  3. the map's rollouts go on (dyna.Dyna.run), `updates` gradient steps per real decision, each batch
     holding `fluid_share` fluid transitions;
  4. the policy, its critics and the optimisers' state are saved (OUT.state.pt), so a killed run resumes
     from its last round with `--resume`; the HDF5 file's episodes are what it resumes from.

The decisions counted are the solver's (four a period); the policy chooses at one in four of them.
"""

from __future__ import annotations

import io
import json
import time
from pathlib import Path

import h5py
import numpy as np
import torch

from ..controllers.polyline import Polyline
from ..controllers.route import RoutePolicy
from ..episode import CONTACT_CELLS
from ..errors import ConfigError
from ..files import read_torch, torch_bytes, write_text, write_torch
from ..scales import D0
from ..swimmer.state import COL
from .dyna import Buffer
from .model_world import Rewards, period_reward
from .settings import FinetuneConfig

LEARNER_STATE = ("policy", "critic", "target", "opt_pi", "opt_q")  # what OUT.state.pt holds to resume from





class SamplingRoute(RoutePolicy):
    """The route policy sampling its stroke at each choice (seeded), recording what it saw and did."""

    def __init__(self, payload: dict, seed: int):
        super().__init__(payload, "finetune")
        self.rng = np.random.default_rng(seed)
        self.choices: list[dict] = []

    def act(self, rows: np.ndarray, target: np.ndarray, path: np.ndarray | None = None, clearance=None,
            nearest=None) -> int:
        rows = np.asarray(rows, dtype=float)
        quarter = int(rows[-1, COL["quarter"]] + 1) % 4
        if quarter != 0:
            return int(rows[-quarter, COL["action"]])
        centre = rows[-1, [COL["centre_x"], COL["centre_y"]]]
        route = np.asarray(path if path is not None and len(path) >= 2 else [centre, target], dtype=float)
        state = self.state_at(rows, np.asarray(target, float), route, clearance)
        p = torch.softmax(self.logits_at(state).double(), -1).numpy()
        action = int(np.searchsorted(np.cumsum(p), self.rng.random() * p.sum()))
        self.choices.append({"decision": len(rows) - 1, "state": state, "action": action, "route": route,
                             "centre": centre})
        return min(action, 3)


def fluid_episode(job: tuple) -> dict:
    """One mission in the fluid with the sampling policy: (mission dict, base folder, policy file bytes, seed,
    rewards) -> its transitions and what happened."""
    document, base_dir, payload_bytes, seed, rewards = job
    from ..mission import Mission

    started = time.perf_counter()
    payload = torch.load(io.BytesIO(payload_bytes), weights_only=True)
    policy = SamplingRoute(payload, seed)
    mission = Mission.from_dict(document, base_dir=base_dir)
    summary, run = mission.swim(controller=policy)
    rows, gaps = np.array(run.log.rows), np.array(run.log.gaps, dtype=float)
    h = mission.scene.flow.grid().h
    r = Rewards(**rewards)
    choices, s, a, reward, s2, done = policy.choices, [], [], [], [], []
    ends = [c["decision"] for c in choices[1:]] + [len(rows) - 1]
    for c, end, nxt in zip(choices, ends, choices[1:] + [None]):
        if nxt is None and summary["status"] != "arrived":
            break  # the last choice's period did not end at a choice or at the target: no transition
        route = Polyline(c["route"])
        after = rows[end, [COL["centre_x"], COL["centre_y"]]]
        room = np.array([nxt["state"][-7] * D0 if nxt is not None else np.inf])  # the centre's clearance feature
        touched = np.array([bool(np.any(gaps[c["decision"]:end] <= CONTACT_CELLS * h))])
        along = route.project(c["centre"][None], high=2 * D0)[0]
        value, _, ended = period_reward(route, along, c["centre"][None], after[None], room, r, touched)
        s.append(c["state"])
        a.append(c["action"])
        reward.append(float(value[0]))
        s2.append(c["state"] if nxt is None else nxt["state"])
        done.append(nxt is None or bool(ended[0]))
    return {"name": mission.spec.name, "status": summary["status"], "t_over_T": float(summary["t_over_T"]),
            "decisions": int(summary["decisions"]), "seconds": time.perf_counter() - started,
            "s": np.array(s, np.float32).reshape(-1, len(policy.mean)), "a": np.array(a, np.int64),
            "r": np.array(reward, np.float32), "s2": np.array(s2, np.float32).reshape(-1, len(policy.mean)),
            "d": np.array(done, bool)}


def append_episode(path: Path, episode: dict) -> None:
    """Append an episode's transitions to the HDF5 file (one group per episode, written whole, then counted)."""
    with h5py.File(path, "a") as f:
        k = int(f.attrs.get("episodes", 0))
        g = f.create_group(f"episode_{k:05d}")
        for name in ("s", "a", "r", "s2", "d"):
            g.create_dataset(name, data=episode[name])
        for name in ("name", "status", "t_over_T", "decisions", "seconds"):
            g.attrs[name] = episode[name]
        f.attrs["episodes"] = k + 1
        f.attrs["decisions"] = int(f.attrs.get("decisions", 0)) + episode["decisions"]


def read_episodes(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with h5py.File(path, "r") as f:
        return [{**{n: g[n][()] for n in ("s", "a", "r", "s2", "d")}, **dict(g.attrs)}
                for g in (f[f"episode_{k:05d}"] for k in range(int(f.attrs.get("episodes", 0))))]


CAMPAIGNS = Path("missions") / "campaigns"  # relative to the current folder: a clone's root


def finetune(policy_path: Path, suite_path: Path, out: Path, config: FinetuneConfig = FinetuneConfig(),
             families: list[str] | None = None, workers: int | None = None, cluster: str | None = None,
             resume: bool = False, progress=None, campaigns: Path = CAMPAIGNS) -> dict:
    """Fine-tune the route policy in `policy_path`; writes OUT, OUT.json, OUT.fluid.h5 and OUT.state.pt.
    The campaigns it was trained on are read where its card says they were, else from `campaigns`."""
    from ..controllers import SHIPPED_DIR
    from ..controllers.period_map import load as load_map
    from ..controllers.route import load_route_policy, save_route_policy
    from ..runs import run_jobs
    from ..suites.schema import load_suite
    from . import dyna
    from .model_world import suite_courses
    from .recipe import NAVIGATE_FAMILIES
    from .sac import Learner, Normaliser, SACConfig
    from .training import load_data

    out = Path(out)
    if out.suffix != ".pt":
        raise ConfigError(f"out: a policy file ends in .pt, got {out}")
    fluid_file, state_file = out.with_suffix(".fluid.h5"), out.with_suffix(".state.pt")
    if not resume and (fluid_file.exists() or state_file.exists()):
        raise ConfigError(f"--out: {fluid_file} or {state_file} holds an earlier fine-tuning; pass --resume")
    base = load_route_policy(policy_path)
    if "critic" not in base.meta:
        raise ConfigError(f"policy: {policy_path} carries no critics (trained before they were saved); retrain it")
    card = json.loads(base.meta["card"]["card"])
    recipe = card["recipe"]
    families = families or recipe.get("families") or NAVIGATE_FAMILIES
    suite = load_suite(suite_path)
    sac = SACConfig(**card["sac"])
    dyna_config = dyna.DynaConfig(**card["dyna"])
    rewards = Rewards(**card["rewards"])
    norm = Normaliser(base.mean, base.std)
    learner = Learner(sac, len(base.mean), norm, with_prior=base.prior is not None)
    learner.policy.load_state_dict(base.meta["state_dict"])
    learner.critic.load_state_dict(base.meta["critic"])
    learner.target.load_state_dict(base.meta["target"])
    if resume and state_file.exists():
        saved = read_torch(state_file)
        for name in LEARNER_STATE:
            getattr(learner, name).load_state_dict(saved[name])
    # the map and the campaigns the policy was trained with: where they were, else the shipped map and the
    # campaigns of the same names in `campaigns`
    def found(path: str | None, name: str, place: Path) -> Path:
        for candidate in ([Path(path)] if path else []) + [place / name]:
            if candidate.exists():
                return candidate
        raise ConfigError(f"policy: {policy_path} was trained with {name}, found neither where it was nor in "
                          f"{place} (run from the repository's root)")
    map_path = found(card["map"].get("path"), card["map"]["file"], SHIPPED_DIR)
    paths = card.get("dataset_paths") or [None] * len(recipe["datasets"])
    data = [found(p, d, Path(campaigns)) for p, d in zip(paths, recipe["datasets"])]
    model, _ = load_map(map_path)
    _, histories, _, _ = load_data(data)
    courses = suite_courses(suite, families, dyna_config.courses_first, dyna_config.courses_per_family)
    loop = dyna.Dyna(model, courses, histories, dyna_config, sac, rewards, learner=learner, norm=norm,
                     prior=base.prior_strokes)
    fluid = Buffer(200_000, len(base.mean))
    episodes = read_episodes(fluid_file)
    def keep(e: dict) -> None:
        fluid.add(norm(e["s"]), e["a"], e["r"], norm(e["s2"]), e["d"], base.prior_strokes(e["s"]),
                  base.prior_strokes(e["s2"]))
    for e in episodes:
        keep(e)
    decisions = sum(int(e["decisions"]) for e in episodes)
    started = time.perf_counter()
    names = [f for f in families if suite.mission(f, config.first_seed).get("kind", "navigate") == "navigate"]
    while decisions < config.decisions:
        policy_bytes = torch_bytes({**base.meta, "state_dict": learner.policy.state_dict()})
        jobs = []
        for k in range(len(episodes), len(episodes) + config.episodes):
            family, seed = names[k % len(names)], config.first_seed + k // len(names)
            document = suite.mission(family, seed)
            document["limits"] = {**document.get("limits", {}), "periods": config.periods}
            document["output"] = {"record": False, "map": False}
            jobs.append((document, str(suite.base_dir), policy_bytes, config.seed * 100_000 + k, rewards.model_dump()))
        finished = []
        run_jobs(fluid_episode, jobs, finished.append, workers or config.episodes, cluster)
        collected = 0
        for e in sorted(finished, key=lambda e: e["name"]):
            append_episode(fluid_file, e)
            episodes.append(e)
            keep(e)
            collected += e["decisions"]
        decisions += collected
        # the map's rollouts go on with the fluid's transitions in every batch: as many gradient steps as asked
        periods = int(np.ceil(config.updates * collected * 1000 / dyna_config.updates))
        loop.run(periods, extra=fluid, extra_share=config.fluid_share)
        write_torch(state_file, {name: getattr(learner, name).state_dict() for name in LEARNER_STATE})
        if progress:
            progress(min(decisions, config.decisions), config.decisions)
    seconds = time.perf_counter() - started
    statuses = [str(e["status"]) for e in episodes]
    result = {
        "state": "route", "finetuned_from": Path(policy_path).name, "suite": Path(suite_path).name,
        "families": families, "config": config.model_dump(), "fluid_episodes": len(episodes),
        "fluid_decisions": int(decisions), "fluid_transitions": int(fluid.n),
        "real_decisions": int(card["real_decisions"] + decisions),
        "arrived": statuses.count("arrived"), "statuses": {s: statuses.count(s) for s in sorted(set(statuses))},
        "simulated_periods_more": int(loop.made), "gradient_steps_more": int(loop.steps),
        "seconds": round(seconds, 1), "decisions_per_minute": round(60 * decisions / max(seconds, 1e-9), 1),
        "base_card": card,
    }
    save_route_policy(out, learner.policy, norm.mean, norm.std, sac.hidden, base.length,
                      {"card": json.dumps({**card, "finetune": {k: v for k, v in result.items() if k != "base_card"}})},
                      base.prior, {"critic": learner.critic.state_dict(), "target": learner.target.state_dict()},
                      base.meta.get("prior_policy"))
    write_text(out.with_suffix(".json"), json.dumps(result, indent=1))
    return result

