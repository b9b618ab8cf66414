"""Learned policies as files (state_dict plus metadata, loaded with weights_only=True) and controllers by name.

A controller is any object with `name`, `reset()` and `act(rows, target) -> int` (the missions'
Controller protocol): rows are the raw ROW_FIELDS rows so far, the first from record_now(), and
target is the current pilot point. `load_controller` resolves a shipped policy's name, a path to a
.pt file, "heading" (the transparent rule controller of jellymission.planning.heading), or several
policies joined by "+" (an ensemble).
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import torch

from ..errors import ConfigError
from ..runs import write_atomic
from ..swimmer.sensors import SENSORS
from ..swimmer.state import STATE_KINDS
from .env import observation
from .mpc import load_mpc
from .period_map import FORMAT as MAP_FORMAT
from .sac import N_ACTIONS, Mirrored, Trained, mlp, prior_logits

FORMAT = "jellymission-policy/1"
SHIPPED_DIR = Path(__file__).parent / "shipped"
# shipped names -> files in SHIPPED_DIR. `force15` names the force15 variant of the better sensor by the
# single-obstacle comparison (README, Learning). Twenty layouts do not separate the two (lagrangian 10/20,
# 12/20 and, learned on the heading rule, 16/20 targets in three rounds; pressure_skin 8/20, 9/20 and 13/20;
# in the third, 5 layouts reached by lagrangian alone and 2 by pressure_skin alone, p = 0.45), so it stays
# pressure_skin, the sensor that feels walls (the lagrangian sum of a massless bell is minus its own
# muscle loads).
SHIPPED = {"force15": "force15-pressure_skin.pt", "baseline12": "baseline12.pt",
           "force15-lagrangian": "force15-lagrangian.pt", "force15-pressure_skin": "force15-pressure_skin.pt"}
MPC_FILE = "mpc.pt"  # `mpc`: the learned period map and the search settings (learning/mpc.py)


def save_network(path: str | Path, state_dict: dict, state: str, sensor: str, mean: np.ndarray, std: np.ndarray,
                 hidden: int, extra: dict | None = None, norm_after_activation: bool = False,
                 prior: dict | None = None, symmetric: bool = False) -> Path:
    """Write a policy network (an mlp() whose largest output is the action) and what it needs to run; with
    a prior ({"rule": "heading", "epsilon", "threshold_deg", "lookahead"}) the action is the largest of
    the outputs plus log pi0 of the rule's action (sac.py, "Prior")."""
    path = Path(path)
    payload = {
        "format": FORMAT, "state": state, "sensor": sensor, "obs_size": STATE_KINDS[state], "hidden": int(hidden),
        "norm_after_activation": bool(norm_after_activation),
        "mean": torch.as_tensor(np.asarray(mean), dtype=torch.float64),
        "std": torch.as_tensor(np.asarray(std), dtype=torch.float64),
        "state_dict": {k: v.detach().clone() for k, v in state_dict.items()}, "extra": dict(extra or {}),
    }
    if prior is not None:
        payload["prior"] = dict(prior)
    if symmetric:  # the network is the inner net of sac.Mirrored, rebuilt from state, mean and std on loading
        payload["symmetric"] = True
    buffer = io.BytesIO()
    torch.save(payload, buffer)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, buffer.getvalue())
    return path


def save_policy(path: str | Path, trained: Trained, state: str, sensor: str, extra: dict | None = None) -> Path:
    """Write a trained SAC policy with its state kind, sensor, normalisation and config."""
    from ..planning.heading import LOOKAHEAD, THRESHOLD_DEG

    extra = {"config": dict(vars(trained.config)), "seconds": float(trained.seconds), **(extra or {})}
    prior = None if trained.prior_epsilon is None else {
        "rule": "heading", "epsilon": float(trained.prior_epsilon), "threshold_deg": float(THRESHOLD_DEG),
        "lookahead": float(LOOKAHEAD)}
    symmetric = isinstance(trained.policy, Mirrored)
    net = trained.policy.net if symmetric else trained.policy
    return save_network(path, net.state_dict(), state, sensor, trained.normaliser.mean,
                        trained.normaliser.std, trained.config.hidden, extra, prior=prior, symmetric=symmetric)


class PolicyController:
    """A trained policy as a controller: the greedy action of its network on the normalised state."""

    def __init__(self, payload: dict, name: str):
        self.name = name
        self.state, self.sensor = payload["state"], payload["sensor"]
        self.meta = payload
        self.network = mlp(payload["obs_size"], N_ACTIONS, payload["hidden"], payload.get("norm_after_activation", False))
        self.network.load_state_dict(payload["state_dict"])
        self.mean, self.std = payload["mean"].numpy(), payload["std"].numpy()
        if payload.get("symmetric", False):
            self.network = Mirrored(self.network, self.state, self.mean, self.std)
        self.network.eval()
        self.prior = payload.get("prior")
        self.rule = None
        if self.prior is not None:
            from ..planning.heading import HeadingController

            self.rule = HeadingController(self.prior["threshold_deg"], self.prior["lookahead"])

    def reset(self) -> None:
        """Nothing to clear: the policy (and its prior rule) acts on the last rows only."""

    def probabilities(self, rows: np.ndarray, target: np.ndarray) -> np.ndarray:
        rule = None if self.rule is None else self.rule.act(_history(rows), target)
        return self.probabilities_at(observation(rows, target, self.state, self.sensor), rule)

    def probabilities_at(self, state: np.ndarray, rule_action: int | None = None) -> np.ndarray:
        """Action probabilities at a raw (unnormalised) state; a policy with a prior needs the rule's action."""
        s = (state - self.mean) / self.std
        with torch.no_grad():
            logits = self.network(torch.as_tensor(s, dtype=torch.float32)[None])[0]
            if self.prior is not None:
                if rule_action is None:
                    raise ValueError(f"policy {self.name} learned on the heading rule: give the rule's action")
                logits = logits + prior_logits(rule_action, self.prior["epsilon"])
            return torch.softmax(logits, -1).numpy()

    def act(self, rows: np.ndarray, target: np.ndarray) -> int:
        return int(np.argmax(self.probabilities(rows, target)))


class EnsembleController:
    """Policies of one state kind as one controller: the greedy action of their mean action probabilities.

    Policies trained alike from different seeds differ in time to target by several periods (README,
    Learning); the mean of their probabilities is a way to use that spread without choosing a seed."""

    def __init__(self, members: list[PolicyController], name: str):
        kinds = {(m.state, m.sensor if m.state == "force15" else None, json.dumps(m.prior, sort_keys=True))
                 for m in members}
        if len(kinds) != 1:
            raise ConfigError(f"policy: {name}: an ensemble's members must share state, sensor and prior, got "
                              + ", ".join(f"{m.name} ({m.state}, {m.sensor}, prior {m.prior})" for m in members))
        self.members, self.name = members, name
        self.state, self.sensor, self.rule = members[0].state, members[0].sensor, members[0].rule

    def reset(self) -> None:
        for m in self.members:
            m.reset()

    def probabilities(self, rows: np.ndarray, target: np.ndarray) -> np.ndarray:
        state = observation(rows, target, self.state, self.sensor)  # the members share it
        rule = None if self.rule is None else self.rule.act(_history(rows), target)
        return np.mean([m.probabilities_at(state, rule) for m in self.members], axis=0)

    def act(self, rows: np.ndarray, target: np.ndarray) -> int:
        return int(np.argmax(self.probabilities(rows, target)))


def _history(rows: np.ndarray) -> np.ndarray:
    """The rows as the rule reads them: a lone first row stands for its own predecessor (as observation())."""
    rows = np.asarray(rows, float)
    return rows if len(rows) >= 2 else np.vstack([rows[-1:], rows[-1:]])


def load_policy(path: str | Path, sensor: str | None = None, state: str | None = None) -> PolicyController:
    """A policy file as a controller; a file that is not one, or whose state or sensor differs from what
    the caller runs, is a ConfigError of one line naming the file."""
    path = Path(path)
    try:
        payload = torch.load(path, weights_only=True, map_location="cpu")
    except FileNotFoundError:
        raise ConfigError(f"policy: {path}: no such file") from None
    except Exception as e:  # torch reports a bad or unsafe pickle in many ways; all mean "not a policy file"
        raise ConfigError(f"policy: {path}: not a policy file ({type(e).__name__})") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ConfigError(f"policy: {path}: not a {FORMAT} file")
    kind, obs_size = payload.get("state"), payload.get("obs_size")
    if kind not in STATE_KINDS or payload.get("sensor") not in SENSORS:
        raise ConfigError(f"policy: {path}: unknown state {kind!r} or sensor {payload.get('sensor')!r}")
    first = payload["state_dict"].get("0.weight")
    if obs_size != STATE_KINDS[kind] or first is None or first.shape[1] != obs_size or len(payload["mean"]) != obs_size:
        raise ConfigError(f"policy: {path}: its network takes {None if first is None else first.shape[1]} inputs, "
                          f"but a {kind} state has {STATE_KINDS[kind]}")
    if state is not None and state != kind:
        raise ConfigError(f"policy: {path} takes the {kind} state ({obs_size} inputs), not {state} "
                          f"({STATE_KINDS.get(state, '?')})")
    if sensor is not None and sensor != payload["sensor"] and kind == "force15":
        raise ConfigError(f"policy: {path} was trained on the {payload['sensor']} sensor, the swimmer has {sensor}")
    return PolicyController(payload, path.stem)


def load_controller(spec: str, base_dir: Path | None = None, sensor: str | None = None):
    """The controller `spec` names: "heading", "mpc" (learning/mpc.py), a shipped policy (force15,
    baseline12, ...) or a .pt path (a policy or a period-map file, relative to base_dir when given), or
    several of the policies joined by "+" (an EnsembleController)."""
    if "+" in spec:
        members = [load_controller(part, base_dir, sensor) for part in spec.split("+")]
        if not all(isinstance(m, PolicyController) for m in members) or len(members) < 2:
            raise ConfigError(f"policy: {spec!r}: an ensemble joins two or more learned policies with '+'")
        return EnsembleController(members, "+".join(m.name for m in members))
    if spec == "heading":
        try:
            from ..planning.heading import HeadingController
        except ModuleNotFoundError:
            raise ConfigError("policy: the heading controller (jellymission.planning.heading) is not installed") from None
        return HeadingController()
    if spec in SHIPPED:
        path = SHIPPED_DIR / SHIPPED[spec]
        if not path.exists():
            raise ConfigError(f"policy: shipped policy {spec!r} is not in this installation ({path})")
        controller = load_policy(path, sensor)
        controller.name = spec
        return controller
    if spec == "mpc":
        return load_mpc(SHIPPED_DIR / MPC_FILE, "mpc")
    path = Path(spec)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if path.suffix != ".pt":
        raise ConfigError(f"policy: {spec!r} is neither heading, mpc, a shipped policy ({', '.join(SHIPPED)}) "
                          "nor a .pt file")
    if _format(path) == MAP_FORMAT:
        return load_mpc(path)
    return load_policy(path, sensor)


def _format(path: Path) -> str | None:
    """The format a .pt file declares (None when it is not ours; load_policy then says why)."""
    try:
        payload = torch.load(path, weights_only=True, map_location="cpu")
    except Exception:
        return None
    return payload.get("format") if isinstance(payload, dict) else None
