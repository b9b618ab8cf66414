"""From dataset files to a saved controller: SAC policies (relabel and mirror the raw rows, train, write curves
and a card), the period map of the mpc controller, and route policies trained in that map (dyna.py)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from ..controllers.mpc import save_mpc
from ..controllers.networks import prior_logits
from ..controllers.policy import save_policy
from ..errors import ConfigError
from ..files import write_text, write_torch
from ..swimmer.actions import N_ACTIONS
from . import augment, dataset
from .campaign import nearest_boundary
from .fit_map import fit
from .recipe import Recipe
from .sac import Trained, train, write_curves


def greedy_choices(trained: Trained, transitions: augment.Transitions) -> dict:
    """How often the trained policy's greedy action is each action on the data's choice states (those
    whose action matters), beside the data's own counts: a policy that collapses onto one action (a
    known failure of offline learning) shows here before any fluid is spent evaluating it."""
    choice = ~transitions.free
    s = torch.as_tensor(trained.normaliser(transitions.s[choice]), dtype=torch.float32)
    with torch.no_grad():
        logits = trained.policy(s)
        if trained.prior_epsilon is not None:
            logits = logits + prior_logits(transitions.prior[choice], trained.prior_epsilon)
        greedy = logits.argmax(1).numpy()
    out = {"greedy": np.bincount(greedy, minlength=N_ACTIONS).tolist(),
           "data": np.bincount(transitions.a[choice], minlength=N_ACTIONS).tolist()}
    if trained.prior_epsilon is not None:  # how often the policy overrules the rule it learned on
        out["rule"] = np.bincount(transitions.prior[choice], minlength=N_ACTIONS).tolist()
        out["leaves_rule"] = float(np.mean(greedy != transitions.prior[choice]))
    return out


# the coupling scheme may differ: the one-solve and two-solve couplings pass and miss the same stepping
# checks within 0.3 points (docs/solver.md, "The one-solve coupling"), so their rows describe one swimmer
_SAME = ("stepping", "dt", "grid", "resolution", "box", "stroke", "regulation")


def load_data(paths: list[Path]) -> tuple[dict, list[np.ndarray], list[dict], list[dict]]:
    """The first file's attributes, every file's episodes' rows, what each file held, and each episode's
    world; files whose solver or bell differ are refused, since their transitions would not describe
    one swimmer."""
    attrs, rows, held, worlds = None, [], [], []
    for path in paths:
        data = dataset.load(path)
        if attrs is None:
            attrs = data.attrs
        else:
            differ = [k for k in _SAME if data.attrs.get(k) != attrs.get(k)]
            if differ:
                raise ConfigError(f"{path}: its {', '.join(differ)} differ from {paths[0]}'s; train on one solver")
        rows += [e.rows for e in data.episodes]
        worlds += [e.world for e in data.episodes]
        held.append({"file": Path(path).name, "bytes": Path(path).stat().st_size, "episodes": len(data.episodes),
                     "decisions": data.decisions, "campaign": data.attrs.get("campaign_name")})
    return attrs, rows, held, worlds


def train_policy(recipe: Recipe, out: str | Path, progress=None) -> dict:
    """Train one policy by the recipe; writes OUT (.pt), OUT.curves.csv/png and OUT.json (the card) and
    returns the card."""
    out = Path(out)
    if out.suffix != ".pt":
        raise ConfigError(f"out: a policy file ends in .pt, got {out}")
    aug, reward, config = (recipe.sections[k] for k in ("augmentation", "reward", "sac"))
    state, sensor = recipe.state, recipe.sensor
    a, episodes, held, _ = load_data(recipe.datasets)
    transitions = augment.build(episodes, state, sensor, aug, constants=reward,
                                stroke=str(a.get("stroke", "pull")), regulation=bool(a.get("regulation", True)))
    trained = train(transitions, config, progress=progress)
    card = {
        "state": state, "sensor": sensor, "recipe": recipe.card(), "dataset": " + ".join(h["file"] for h in held),
        "dataset_bytes": sum(h["bytes"] for h in held), "datasets": held,
        "episodes": len(episodes), "decisions": sum(h["decisions"] for h in held), "relabels": aug.relabels,
        "mirror": aug.mirror, "augmentation": aug.model_dump(),
        "transitions": len(transitions), "free_fraction": float(transitions.free.mean()),
        "reward": reward.model_dump(), "gradient_steps": config.steps, "seed": config.seed, "threads": config.threads,
        "train_seconds": round(trained.seconds, 1), "config": config.model_dump(),
        "data_stepping": {k: a.get(k) for k in ("stepping", "coupling", "dt", "grid", "resolution", "box")},
        "final": trained.curves[-1],
        "choice_state_actions": greedy_choices(trained, transitions),
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    save_policy(out, trained, state, sensor, {"card": json.dumps(card)})
    write_curves(trained.curves, out.with_suffix(""))
    write_text(out.with_suffix(".json"), json.dumps(card, indent=1))
    return card


def fit_period_map(recipe: Recipe, out: str | Path) -> dict:
    """Fit the period map by the recipe; writes OUT (.pt, the map and the mpc controller's search settings:
    `jellymission evaluate OUT` runs it) and OUT.json (its card), and returns the card."""
    out = Path(out)
    if out.suffix != ".pt":
        raise ConfigError(f"out: a period-map file ends in .pt, got {out}")
    config, search = recipe.sections["map"], recipe.sections["search"]
    _, episodes, held, worlds = load_data(recipe.datasets)
    model = fit(episodes, config, held, [nearest_boundary(w) for w in worlds])
    model.card["search"] = search.model_dump()
    model.card["recipe"] = recipe.card()
    save_mpc(out, model, search)
    write_text(out.with_suffix(".json"), json.dumps(model.card, indent=1))
    return model.card


def train_route(recipe: Recipe, out: str | Path, progress=None) -> dict:
    """Train a route policy in the period map's world by the recipe; writes OUT (.pt, a controller), OUT.json
    (its card) and OUT.curves.csv/png (the learning curve in the map), with a distilled prior also
    OUT.student.pt (that prior alone, a controller), and returns the card."""
    from ..controllers import SHIPPED_DIR
    from ..controllers.mpc import load_mpc
    from ..controllers.period_map import load as load_map
    from ..controllers.route import RoutePolicy, route_payload, save_route_policy
    from ..files import versions
    from ..suites.schema import load_suite
    from . import distil, dyna
    from .model_world import suite_courses

    out = Path(out)
    if out.suffix != ".pt":
        raise ConfigError(f"out: a policy file ends in .pt, got {out}")
    teaching, config, rewards, sac = (recipe.sections[k] for k in ("distil", "dyna", "rewards", "sac"))
    map_path = recipe.map or SHIPPED_DIR / "mpc.pt"
    model, _ = load_map(map_path)
    _, episodes, held, _ = load_data(recipe.datasets)
    courses = suite_courses(load_suite(recipe.suite), recipe.families, config.courses_first, config.courses_per_family)
    if not courses:
        raise ConfigError(f"families: {recipe.suite} gives no navigate course from {', '.join(recipe.families)}")
    prior, prior_policy, taught = dyna.the_rule, None, None
    if teaching.teacher == "mpc":
        taught = distil.distil(model, load_mpc(map_path), courses, episodes, teaching, rewards)
        about = {"state": "route", "teacher": "mpc", "map": Path(map_path).name, "recipe": recipe.card(),
                 **{k: taught[k] for k in ("rounds", "in_map", "labels", "seconds", "config")}}
        student = RoutePolicy(route_payload(taught["network"], taught["normaliser"].mean, taught["normaliser"].std,
                                            teaching.hidden, model.config.history, {"card": json.dumps(about)}),
                              "student")
        prior, prior_policy = student.strokes, student.meta
        # the student alone is a controller too: the ablation that tells SAC's part from the distilling's
        write_torch(out.with_suffix(".student.pt"), student.meta)
    trained = dyna.train(model, courses, episodes, config, sac, rewards, progress=progress, prior=prior)
    # the real CFD decisions behind the policy: its histories' datasets and the map's, each file once
    consumed = {h["file"]: h["decisions"] for h in model.card.get("datasets", [])}
    consumed.update({h["file"]: h["decisions"] for h in held})
    card = {
        "state": "route", "recipe": recipe.card(),
        "map": {"file": Path(map_path).name, "path": str(Path(map_path).resolve()), "datasets": model.card.get("datasets")},
        "dataset_paths": [str(Path(p).resolve()) for p in recipe.datasets],
        "datasets": held, "real_decisions": int(sum(consumed.values())), "real_transitions": trained["real_transitions"],
        "real_windows": trained["real_windows"], "simulated_periods": trained["simulated"],
        "gradient_steps": trained["gradient_steps"], "courses": trained["courses"],
        "train_seconds": round(trained["seconds"], 1), "train_cpu_seconds": round(trained["cpu_seconds"], 1),
        "final": trained["curves"][-1], "prior_in_map": trained["prior_in_map"],
        "distil": None if taught is None else {k: taught[k] for k in ("rounds", "in_map", "labels", "seconds", "config")},
        "dyna": config.model_dump(), "rewards": rewards.model_dump(), "sac": sac.model_dump(),
        "versions": versions(),
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    save_route_policy(out, trained["policy"], trained["normaliser"].mean, trained["normaliser"].std, sac.hidden,
                      model.config.history, {"card": json.dumps(card)}, trained["prior_epsilon"],
                      {"critic": trained["learner"].critic.state_dict(), "target": trained["learner"].target.state_dict()},
                      prior_policy)
    write_route_curves(trained["curves"], out.with_suffix(""))
    write_text(out.with_suffix(".json"), json.dumps(card, indent=1))
    return card


def write_route_curves(curves: list[dict], stem: Path) -> None:
    """STEM.curves.csv and STEM.curves.png: success in the map, critic loss and entropy against simulated periods."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..files import write_csv

    write_csv(Path(f"{stem}.curves.csv"), {k: [c[k] for c in curves] for k in curves[0]})
    x = [c["simulated"] for c in curves]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.3))
    axes[0].plot(x, [c["arrived"] for c in curves], label="arrived")
    axes[0].plot(x, [c["touched"] for c in curves], label="touched")
    axes[0].set_title("greedy policy on the courses, in the map")
    axes[0].legend()
    axes[1].semilogy(x, [c["q1_loss"] for c in curves])
    axes[1].set_title("critic loss")
    axes[2].plot(x, [c["entropy"] for c in curves])
    axes[2].set_title("policy entropy")
    for ax in axes:
        ax.set_xlabel("simulated periods")
    fig.tight_layout()
    png = Path(f"{stem}.curves.png")
    tmp = png.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(png)
