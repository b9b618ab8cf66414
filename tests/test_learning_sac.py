"""Offline discrete SAC, policy files and the train/evaluate commands, on the committed campaign sample."""

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
import torch

from jellymission.cli import main
from jellymission.controllers import load as load_controller
from jellymission.controllers.policy import load_policy, save_policy
from jellymission.errors import ConfigError
from jellymission.learning import augment, dataset, sac
from jellymission.learning.augment import Transitions
from jellymission.swimmer.state import COL

SAMPLE = Path(__file__).parent / "data" / "campaign_sample.h5"
QUICK = sac.SACConfig(steps=40, batch=64, log_every=20)


@pytest.fixture(scope="module")
def transitions():
    data = dataset.load(SAMPLE)
    return augment.build([e.rows for e in data.episodes], "force15", "pressure_skin", augment.Augmentation(relabels=2))


def test_same_seed_same_weights_other_seed_other_weights(transitions):
    a, b = sac.train(transitions, QUICK), sac.train(transitions, QUICK)
    c = sac.train(transitions, QUICK.replace(seed=1))
    for k, v in a.policy.state_dict().items():
        assert torch.equal(v, b.policy.state_dict()[k])
    assert any(not torch.equal(v, c.policy.state_dict()[k]) for k, v in a.policy.state_dict().items())
    assert [set(r) for r in a.curves] == [{"step", "q1_loss", "q2_loss", "mean_q", "entropy", "alpha", "policy_loss",
                                            "seconds", "cpu_seconds"}] * 2


def test_twin_critic_is_two_plain_mlps():
    twin = sac.TwinQ(15, 4, 32)
    x = torch.randn(5, 15)
    for member in range(2):
        m = sac.mlp(15, 4, 32)
        with torch.no_grad():
            for k, i in enumerate((0, 3, 6)):
                m[i].weight.copy_(twin.w[k][member].T)
                m[i].bias.copy_(twin.b[k][member, 0])
            for k, i in enumerate((1, 4)):
                m[i].weight.copy_(twin.g[k][member, 0])
                m[i].bias.copy_(twin.beta[k][member, 0])
            assert torch.allclose(twin(x)[member], m(x), atol=1e-6)


def _bandit(n=512, seed=0):
    """One-step episodes in 32 contexts, each seen with every action (as random-action data is): action 2
    pays 1 where the first state coordinate is positive, action 1 elsewhere."""
    rng = np.random.default_rng(seed)
    s = rng.normal(size=(32, 12))[rng.integers(0, 32, n)]
    a = rng.integers(0, 4, n)
    best = np.where(s[:, 0] > 0, 2, 1)
    return Transitions(s, a, (a == best).astype(float), s, np.ones(n, bool), np.zeros(n, bool)), best


def test_learns_the_best_action_of_a_contextual_bandit():
    data, best = _bandit()
    trained = sac.train(data, sac.SACConfig(steps=600, batch=128, lr=3e-3, log_every=100))
    with torch.no_grad():
        greedy = trained.policy(torch.as_tensor(trained.normaliser(data.s), dtype=torch.float32)).argmax(1).numpy()
    assert (greedy == best).mean() > 0.9
    assert trained.curves[-1]["q1_loss"] < trained.curves[0]["q1_loss"]


def test_free_transitions_teach_every_action():
    """Where the action could not matter, its value is learned for all four actions, not only the one logged."""
    data, _ = _bandit()
    data = Transitions(data.s, np.zeros(len(data.a), int), np.ones(len(data.a)), data.s2, data.done,
                       np.ones(len(data.a), bool))
    trained = sac.train(data, sac.SACConfig(steps=400, batch=128, lr=3e-3, log_every=100))
    probs = torch.softmax(trained.policy(torch.as_tensor(trained.normaliser(data.s), dtype=torch.float32)), -1)
    assert probs.mean(0).min() > 0.1  # no action looks worse than another: all pay 1


def test_policy_file_round_trip_and_refusals(tmp_path, transitions):
    trained = sac.train(transitions, QUICK)
    path = save_policy(tmp_path / "p.pt", trained, "force15", "pressure_skin")
    torch.load(path, weights_only=True)  # the file is plain tensors and containers
    controller = load_controller(str(path))
    data = dataset.load(SAMPLE)
    rows, target = data.episodes[0].rows[:5], np.array([0.8, 0.8])
    assert controller.act(rows, target) in range(4) and controller.act(rows[:1], target) in range(4)
    assert np.isclose(controller.probabilities(rows, target).sum(), 1)
    with pytest.raises(ConfigError, match="lagrangian"):
        load_policy(path, sensor="lagrangian")
    with pytest.raises(ConfigError, match="baseline12"):
        load_policy(path, state="baseline12")
    bad = torch.load(path, weights_only=True)
    bad["obs_size"] = 12
    torch.save(bad, tmp_path / "bad.pt")
    with pytest.raises(ConfigError, match="inputs"):
        load_policy(tmp_path / "bad.pt")
    (tmp_path / "junk.pt").write_bytes(b"not a pickle")
    with pytest.raises(ConfigError, match="not a policy file"):
        load_controller(str(tmp_path / "junk.pt"))
    with pytest.raises(ConfigError, match="neither"):
        load_controller("nonsense")


def test_train_and_evaluate_commands(tmp_path, capsys):
    out = tmp_path / "pol.pt"
    assert main(["train", str(SAMPLE), "--state", "baseline12", "--out", str(out), "--sac.steps", "30", "--no-progress"]) == 0
    card = json.loads(out.with_suffix(".json").read_text())
    assert card["state"] == "baseline12" and card["gradient_steps"] == 30 and card["relabels"] == 20
    assert card["data_stepping"]["stepping"] == "fast" and card["reward"]["done_distance"] == 0.1
    shares = card["choice_state_actions"]  # A0..A3 counts on the states whose action matters
    assert len(shares["greedy"]) == 4 and sum(shares["greedy"]) == sum(shares["data"]) > 0
    for suffix in (".curves.csv", ".curves.png"):
        assert (tmp_path / f"pol{suffix}").stat().st_size > 0
    bad = tmp_path / "bad.pt"
    for flag in ("reward.done-distance", "sac.gamma", "augmentation.pilot-radius", "augmentation.half-width",
                 "reward.heading", "sac.prior-alpha", "sac.prior-epsilon", "sac.steps"):
        assert main(["train", str(SAMPLE), "--state", "baseline12", "--out", str(bad), f"--{flag}", "-1",
                     "--no-progress"]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and flag.replace("-", "_") in err and not bad.exists()
    piloted = tmp_path / "piloted.pt"
    assert main(["train", str(SAMPLE), "--state", "force15", "--out", str(piloted), "--sac.steps", "5",
                 "--no-augmentation.rotate", "--augmentation.pilot-radius", "none", "--augmentation.half-width", "0.5",
                 "--augmentation.prior", "none", "--reward.heading", "0.5", "--no-progress"]) == 0
    card = json.loads(piloted.with_suffix(".json").read_text())
    assert card["augmentation"] == {"relabels": 20, "half_width": 0.5, "mirror": True, "rotate": False,
                                    "pilot_radius": None, "prior": None, "seed": 0}
    assert card["reward"]["heading"] == 0.5
    two = tmp_path / "two.pt"
    assert main(["train", str(SAMPLE), str(SAMPLE), "--state", "baseline12", "--out", str(two), "--sac.steps", "5",
                 "--no-progress"]) == 0
    both = json.loads(two.with_suffix(".json").read_text())
    assert both["episodes"] == 2 * card["episodes"] and len(both["datasets"]) == 2
    other = tmp_path / "other.h5"
    shutil.copyfile(SAMPLE, other)
    with h5py.File(other, "r+") as f:
        f.attrs["dt"] = 1e-3
    capsys.readouterr()
    assert main(["train", str(SAMPLE), str(other), "--state", "baseline12", "--out", str(bad), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "other.h5" in err and "dt" in err and not bad.exists()
    capsys.readouterr()
    ev = tmp_path / "ev"
    args = ["evaluate", str(out), "--layouts", "1", "--periods", "0.5", "--resolution", "8", "--out", str(ev),
            "--no-progress", "--baseline", "pol"]
    assert main(args) == 0
    summary = json.loads((ev / "summary.json").read_text())  # the navigation suite's single_obstacle family
    entry = summary["families"]["single_obstacle"]["controllers"]["pol"]
    assert entry["runs"] == 1 and summary["solver"]["stepping"] == "fast" and summary["solver"]["resolution"] == 8
    run = json.loads((ev / "runs" / "single_obstacle__1000__pol.json").read_text())
    assert len(run["track"]) == 3 and run["status"] == "period_limit" and run["mission"]["limits"]["periods"] == 0.5
    assert entry["time_capped_mean_T"] == 0.5  # the one failure counts at the limit
    assert sum(entry["actions"].values()) == 2 and (ev / "trajectories_single_obstacle.png").exists()
    stamp = (ev / "runs" / "single_obstacle__1000__pol.json").stat().st_mtime_ns
    assert main(args) == 0  # resumed: the finished run is not redone
    assert (ev / "runs" / "single_obstacle__1000__pol.json").stat().st_mtime_ns == stamp
    capsys.readouterr()
    (tmp_path / "junk.pt").write_bytes(b"xx")
    assert main(["evaluate", str(tmp_path / "junk.pt"), "--out", str(tmp_path / "e2"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "junk.pt" in err


def test_heading_and_shipped_names_resolve():
    heading = load_controller("heading")
    assert heading.name == "heading"
    for name, state in (("force15", "force15"), ("baseline12", "baseline12"), ("force15-lagrangian", "force15")):
        shipped = load_controller(name)
        assert shipped.name == name and shipped.state_kind == state
    with pytest.raises(ConfigError, match="shipped|neither"):
        load_controller("force15-nonexistent")


def test_ensemble_acts_on_its_members_mean_probabilities():
    rows = np.zeros((2, len(COL)))
    rows[:, COL["apex_y"]] = 0.1
    rows[1, [COL["centre_x"], COL["centre_y"]]] = 0.002, 0.003
    here = Path(__file__).parent / "data" / "policies"
    first, other = here / "baseline12-seed2.pt", here / "baseline12-seed1.pt"
    members = [load_controller(str(n)) for n in (first, other)]
    ensemble = load_controller(f"{first}+{other}")
    assert ensemble.name == "baseline12-seed2+baseline12-seed1"
    for target in ([0.5, 0.5], [-0.3, 0.1], [0.0, -0.4]):
        mean = np.mean([m.probabilities(rows, np.array(target)) for m in members], axis=0)
        assert np.allclose(ensemble.probabilities(rows, np.array(target)), mean)
        assert ensemble.act(rows, np.array(target)) == int(np.argmax(mean))
    assert not np.allclose(*[m.probabilities(rows, np.array([0.5, 0.5])) for m in members])
    with pytest.raises(ConfigError, match="share state"):
        load_controller("force15-lagrangian+force15-pressure_skin")
    with pytest.raises(ConfigError, match="prior"):  # the shipped baseline12 learned on the heading rule
        load_controller(f"baseline12+{other}")
    with pytest.raises(ConfigError, match="two or more learned"):
        load_controller("heading+baseline12")


def test_a_transition_of_k_decisions_is_discounted_by_gamma_to_the_k():
    """Reward 1 for ever: Q = 1 / (1 - gamma^k) when each transition spans k decisions (plus the small
    entropy bonus), 2 for k = 1 and 4/3 for k = 2 at gamma = 0.5."""
    data, _ = _bandit()
    values = {}
    for k in (1, 2):
        loop = Transitions(data.s, data.a, np.ones(len(data.a)), data.s, np.zeros(len(data.a), bool),
                           np.ones(len(data.a), bool), np.full(len(data.a), k))
        trained = sac.train(loop, sac.SACConfig(steps=600, batch=128, lr=3e-3, gamma=0.5, tau=0.05, log_every=100))
        values[k] = trained.curves[-1]["mean_q"]
    assert values[1] == pytest.approx(2.0, abs=0.15) and values[2] == pytest.approx(4 / 3, abs=0.1)


def _with_rule(data: Transitions, rule: np.ndarray) -> Transitions:
    return Transitions(data.s, data.a, data.r, data.s2, data.done, data.free, None, rule, rule)


def test_a_prior_is_kept_where_the_data_is_silent_and_left_where_it_is_not():
    """Residual learning on a rule: with every action paying the same the policy is the rule's, action 3
    here; with the bandit's rewards (a gap of 1, well above alpha log((1 - eps) / (eps / 3)) = 0.33)
    it leaves the rule for the best action."""
    data, best = _bandit()
    rule = np.full(len(data.a), 3)
    config = sac.SACConfig(steps=600, batch=128, lr=3e-3, prior_alpha=0.1, log_every=100)

    def greedy(d):
        trained = sac.train(d, config)
        assert trained.prior_epsilon == config.prior_epsilon and trained.curves[-1]["alpha"] == pytest.approx(0.1)
        with torch.no_grad():
            logits = trained.policy(torch.as_tensor(trained.normaliser(d.s), dtype=torch.float32))
            return (logits + sac.prior_logits(d.prior, config.prior_epsilon)).argmax(1).numpy()

    flat = Transitions(data.s, data.a, np.ones(len(data.a)), data.s2, data.done, data.free)
    assert (greedy(_with_rule(flat, rule)) == 3).mean() > 0.95
    assert (greedy(_with_rule(data, rule)) == best).mean() > 0.9


def test_prior_transitions_carry_the_rules_actions_and_policy_files_apply_them(tmp_path):
    """augment's prior actions are HeadingController's on the (mirrored) rows; a policy learned on the
    rule acts as net(s) + log pi0 of the rule's action at evaluation too, and ensembles must share it."""
    from jellymission.controllers.heading import HeadingController, rule_actions

    data = dataset.load(SAMPLE)
    rule = HeadingController()
    for rows in [e.rows for e in data.episodes[:3]] + [augment.mirror_rows(data.episodes[0].rows)]:
        target = rows[2, [COL["centre_x"], COL["centre_y"]]] + 0.2
        assert [rule.act(rows[:k + 1] if k else rows[[0, 0]], target) for k in range(len(rows))] == \
            rule_actions(rows, target).tolist()
    aug = augment.Augmentation(relabels=2, prior="heading")
    t = augment.build([e.rows for e in data.episodes], "baseline12", "pressure_skin", aug)
    assert t.prior.shape == t.a.shape == t.prior2.shape and set(np.unique(t.prior)) <= {0, 1, 2}
    trained = sac.train(t, QUICK)
    path = save_policy(tmp_path / "p.pt", trained, "baseline12", "pressure_skin")
    controller = load_controller(str(path))
    assert controller.prior["rule"] == "heading"
    rows, target = data.episodes[0].rows[:6], np.array([0.8, 0.8])
    state = controller.probabilities(rows, target)
    s = torch.as_tensor((augment.states(rows[-2:], target, "baseline12", "pressure_skin")[-1] - controller.mean)
                        / controller.std, dtype=torch.float32)
    with torch.no_grad():
        expected = torch.softmax(controller.network(s) + sac.prior_logits(rule.act(rows, target), 0.1), -1).numpy()
    assert np.allclose(state, expected, atol=1e-6)
    plain = save_policy(tmp_path / "q.pt", sac.train(augment.build(
        [e.rows for e in data.episodes], "baseline12", "pressure_skin", augment.Augmentation(relabels=2, prior=None)),
        QUICK),
        "baseline12", "pressure_skin")
    with pytest.raises(ConfigError, match="prior"):
        load_controller(f"{path}+{plain}")
    assert load_controller(f"{path}+{path}").act(rows, target) == controller.act(rows, target)


RECIPES = Path(__file__).resolve().parents[1] / "missions" / "recipes"


@pytest.mark.parametrize("name", ["baseline12", "force15-pressure_skin", "force15-lagrangian"])
def test_shipped_recipes_are_what_made_the_shipped_policies(name):
    """The recipe files resolve to the settings the shipped policies' cards recorded when they were trained."""
    from jellymission.controllers import SHIPPED_DIR
    from jellymission.learning import recipe
    from jellymission.learning.settings import Augmentation, SACConfig
    from jellymission.swimmer.reward import RewardConstants

    r = recipe.load(RECIPES / f"{name}.yaml", "policy")
    card = json.loads((SHIPPED_DIR / f"{name}.json").read_text())
    assert (r.state, r.sensor) == (card["state"], card["sensor"])
    assert r.sections["augmentation"] == Augmentation.from_record(card["augmentation"])
    assert r.sections["reward"] == RewardConstants.from_record(card["reward"])
    assert r.sections["sac"] == SACConfig.from_record(card["config"])
    assert [p.name for p in r.datasets] == [d["file"] for d in card["datasets"]] and all(p.exists() for p in r.datasets)
    assert card["recipe"] == f"missions/recipes/{name}.yaml"


def test_train_from_a_recipe_with_overrides(tmp_path, capsys):
    recipe_file = tmp_path / "r.yaml"
    recipe_file.write_text(f"kind: policy\ndatasets: [{SAMPLE}]\nstate: baseline12\nseed: 4\n"
                           "augmentation: {relabels: 2}\nsac: {gamma: 0.9, steps: 7}\n")
    out = tmp_path / "p.pt"
    assert main(["train", "--recipe", str(recipe_file), "--sac.gamma", "0.8", "--out", str(out), "--no-progress"]) == 0
    card = json.loads(out.with_suffix(".json").read_text())
    assert card["config"]["gamma"] == 0.8 and card["config"]["steps"] == 7 and card["config"]["seed"] == 4
    assert card["augmentation"]["relabels"] == 2 and card["augmentation"]["seed"] == 4
    assert card["recipe"]["file"] == recipe_file.read_text()
    capsys.readouterr()
    for text, field in (("sac: {gama: 0.9}", "sac.gama"), ("kind: map", "kind"), ("seeds: 3", "seeds"),
                        ("augmentation: {relabels: 0}", "augmentation.relabels")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(f"kind: policy\ndatasets: [{SAMPLE}]\nstate: baseline12\n{text}\n"
                       if not text.startswith("kind") else f"{text}\ndatasets: [{SAMPLE}]\n")
        assert main(["train", "--recipe", str(bad), "--out", str(tmp_path / "x.pt"), "--no-progress"]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and field in err and "bad.yaml" in err, err
    assert not (tmp_path / "x.pt").exists()
