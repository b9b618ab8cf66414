"""Learned SAC policies as files (a state_dict and what it needs to run, loaded with weights_only=True)
and as controllers: one policy, or several of one state kind as an ensemble."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from ..errors import ConfigError
from ..files import read_format, write_torch
from ..swimmer.actions import N_ACTIONS
from ..swimmer.sensors import SENSORS
from ..swimmer.state import STATE_KINDS, history, states
from .base import Controller
from .heading import LOOKAHEAD, THRESHOLD_DEG, HeadingController
from .networks import mlp, prior_logits

FORMAT = "jellymission-policy/1"


def save_network(path: str | Path, state_dict: dict, state: str, sensor: str, mean: np.ndarray, std: np.ndarray,
                 hidden: int, extra: dict | None = None, prior: dict | None = None) -> Path:
    """Write a policy network (an mlp() whose largest output is the action) and what it needs to run; with
    a prior ({"rule": "heading", "epsilon", "threshold_deg", "lookahead"}) the action is the largest of
    the outputs plus log pi0 of the rule's action (sac.py, "Prior")."""
    path = Path(path)
    payload = {
        "format": FORMAT, "state": state, "sensor": sensor, "obs_size": STATE_KINDS[state], "hidden": int(hidden),
        "mean": torch.as_tensor(np.asarray(mean), dtype=torch.float64),
        "std": torch.as_tensor(np.asarray(std), dtype=torch.float64),
        "state_dict": {k: v.detach().clone() for k, v in state_dict.items()}, "extra": dict(extra or {}),
    }
    if prior is not None:
        payload["prior"] = dict(prior)
    return write_torch(path, payload)


def save_policy(path: str | Path, trained, state: str, sensor: str, extra: dict | None = None) -> Path:
    """Write a trained SAC policy (learning.sac.Trained) with its state kind, sensor, normalisation and config."""
    extra = {"config": trained.config.model_dump(), "seconds": float(trained.seconds), **(extra or {})}
    prior = None if trained.prior_epsilon is None else {
        "rule": "heading", "epsilon": float(trained.prior_epsilon), "threshold_deg": float(THRESHOLD_DEG),
        "lookahead": float(LOOKAHEAD)}
    return save_network(path, trained.policy.state_dict(), state, sensor, trained.normaliser.mean,
                        trained.normaliser.std, trained.config.hidden, extra, prior=prior)


def observation(rows, target, kind: str, sensor: str) -> np.ndarray:
    """The state a policy sees at the last row (a lone first row stands for its own predecessor)."""
    return states(history(rows)[-2:], target, kind, sensor)[-1]


class PolicyController(Controller):
    """A trained policy as a controller: the greedy action of its network on the normalised state."""

    def __init__(self, payload: dict, name: str):
        self.name = name
        self.state_kind, self.sensor = payload["state"], payload["sensor"]
        self.meta = payload
        if payload.get("norm_after_activation", False):
            raise ConfigError(f"policy: {name}: a network with LayerNorm after ReLU is no longer supported")
        if payload.get("symmetric", False):
            raise ConfigError(f"policy: {name}: an exactly symmetric (Mirrored) network is no longer supported")
        self.network = mlp(payload["obs_size"], N_ACTIONS, payload["hidden"])
        self.network.load_state_dict(payload["state_dict"])
        self.mean, self.std = payload["mean"].numpy(), payload["std"].numpy()
        self.network.eval()
        self.prior = payload.get("prior")
        self.rule = None
        if self.prior is not None:
            self.rule = HeadingController(self.prior["threshold_deg"], self.prior["lookahead"])

    def probabilities(self, rows: np.ndarray, target: np.ndarray) -> np.ndarray:
        rule = None if self.rule is None else self.rule.act(history(rows), target)
        return self.probabilities_at(observation(rows, target, self.state_kind, self.sensor), rule)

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

    def act(self, rows: np.ndarray, target: np.ndarray, path=None, clearance=None) -> int:
        return int(np.argmax(self.probabilities(rows, target)))


class EnsembleController(Controller):
    """Policies of one state kind as one controller: the greedy action of their mean action probabilities.

    Policies trained alike from different seeds differ in time to target by several periods
    (docs/history.md); the mean of their probabilities is a way to use that spread without choosing a seed."""

    def __init__(self, members: list[PolicyController], name: str):
        kinds = {(m.state_kind, m.sensor if m.state_kind == "force15" else None, json.dumps(m.prior, sort_keys=True))
                 for m in members}
        if len(kinds) != 1:
            raise ConfigError(f"policy: {name}: an ensemble's members must share state, sensor and prior, got "
                              + ", ".join(f"{m.name} ({m.state_kind}, {m.sensor}, prior {m.prior})" for m in members))
        self.members, self.name = members, name
        self.state_kind, self.sensor, self.rule = members[0].state_kind, members[0].sensor, members[0].rule

    def reset(self) -> None:
        for m in self.members:
            m.reset()

    def probabilities(self, rows: np.ndarray, target: np.ndarray) -> np.ndarray:
        state = observation(rows, target, self.state_kind, self.sensor)  # the members share it
        rule = None if self.rule is None else self.rule.act(history(rows), target)
        return np.mean([m.probabilities_at(state, rule) for m in self.members], axis=0)

    def act(self, rows: np.ndarray, target: np.ndarray, path=None, clearance=None) -> int:
        return int(np.argmax(self.probabilities(rows, target)))


def load_policy(path: str | Path, sensor: str | None = None, state: str | None = None) -> PolicyController:
    """A policy file as a controller; a file that is not one, or whose state or sensor differs from what
    the caller runs, is a ConfigError of one line naming the file."""
    path = Path(path)
    payload = read_format(path, FORMAT, "policy")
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
