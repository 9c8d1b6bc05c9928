"""Learning an action model until its held-out error stabilises (paper section III-C).

Data: three babble files per model (subgoal.sim.babble), each from its own seed so that they
are independent: training (seed S), validation (S + 1, fixed size) and test (S + 2, n/3 episodes
for Table I, never used for any decision).

Rounds: the training set grows geometrically, n_r = first_round * growth^(r - 1) (250, 500,
1000, ...). After each round the learner is fitted on the successful training episodes (every
candidate setting in LearnConfig.candidates; the one with the lowest validation MAE wins) and
scored on the validation set. Stop rule: after at least min_rounds rounds, stop as soon as the
validation MAE improved by less than rel_tol (3 %) relative to the previous round in each of the
last `patience` (2) rounds (one flat round of a noisy curve does not stop it); at most
max_rounds (6, i.e. 8000 training episodes, which keeps `make models` at a few minutes).
Geometric rounds make the rule mean the same at every n: a fixed step of 250 episodes adds 50 %
more data at n = 500 but 6 % at n = 4000, so "less than 3 % better" would stop a still-improving
curve there.

Learner settings: complete parameter sets (subgoal.learn.specs.learner_candidates: pinned,
not the learner's defaults), one per smoothing constant.

Outputs: models/<world>-<action>.sgmt (fitted on training + validation episodes, as the paper
trained its refinement models on all data; name = action type; features clamped to the training
box; resolution = the last round's validation MAE as the sidecar records it, 10 significant
digits: the acceptance rule of refinement, subgoal/refine.h), models/<world>-<action>.json (n,
MAEs, seeds, simulated data-gathering time, the curve, every learner parameter and the learner's
version, and the hash chain data -> fit input -> table of subgoal.learn.provenance;
deterministic: no wall times), and the learning-curve PNG."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

from subgoal.core.catalogue import action_type
from subgoal.learn import ModelTreeRegressor
from subgoal.learn.csvio import atomic_write_bytes, atomic_write_text
from subgoal.learn.provenance import (LEARNER_VERSION, csv_digest, fit_digest, learner_params,
                                      sha256_hex)
from subgoal.learn.specs import learner_candidates
from subgoal.sim.babble import BabbleData, babble_to_csv, read_babble_csv, sampler_version
from subgoal.core.tables import ModelTable

@dataclass
class LearnConfig:
    first_round: int = 250
    growth: float = 2.0
    min_rounds: int = 3
    max_rounds: int = 6
    rel_tol: float = 0.03
    patience: int = 2
    n_val: int = 1000
    workers: int = 2
    #: learner settings tried on the validation set; empty: the model's
    #: (subgoal.learn.specs.learner_candidates). Each is completed to every learner parameter.
    candidates: tuple[dict[str, Any], ...] = ()

    def round_size(self, r: int) -> int:
        return int(round(self.first_round * self.growth ** (r - 1)))

    def check(self) -> None:
        if self.first_round < 10:
            raise ValueError(f"first round must have at least 10 episodes, got {self.first_round}")
        if self.growth < 1.0:
            raise ValueError(f"growth must be >= 1, got {self.growth}")
        if not 1 <= self.min_rounds <= self.max_rounds:
            raise ValueError(f"need 1 <= min_rounds ({self.min_rounds}) <= max_rounds "
                             f"({self.max_rounds})")
        if self.n_val < 10:
            raise ValueError(f"the validation set needs at least 10 episodes, got {self.n_val}")
        if self.patience < 1:
            raise ValueError(f"patience must be >= 1, got {self.patience}")
        if self.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {self.workers}")

    def for_model(self, world: str, action: str) -> "LearnConfig":
        """This configuration with its candidates complete: every learner parameter, the
        model's own settings when none are given (what the sidecar records)."""
        given = self.candidates or learner_candidates(world, action)
        return replace(self, candidates=tuple(learner_params(ModelTreeRegressor(**c))
                                              for c in given))


def data_files(data_dir: Path, world: str, action: str) -> dict[str, Path]:
    base = Path(data_dir) / f"{world}-{action}"
    return {s: base / f"{s}.csv" for s in ("train", "val", "test")}


def xy(data: BabbleData) -> tuple[np.ndarray, np.ndarray]:
    """Features and durations of the successful episodes."""
    ok = data.success
    return data.features[ok], data.duration[ok]


def mae(pred: np.ndarray, y: np.ndarray) -> float:
    return float(np.mean(np.abs(pred - y))) if len(y) else float("nan")


def fit(X: np.ndarray, y: np.ndarray, params: dict[str, Any],
        feature_names: list[str]) -> ModelTreeRegressor:
    if len(y) < 8:
        raise ValueError(f"only {len(y)} successful episodes: too few to learn from")
    return ModelTreeRegressor(**params).fit(X, y, feature_names=feature_names)


@dataclass
class RoundResult:
    n_train: int
    n_success: int
    val_mae: float
    val_mae_per_candidate: list[float]
    best: int


@dataclass
class LearnResult:
    world: str
    action: str
    seed: int
    rounds: list[RoundResult]
    stop_reason: str
    learner: dict[str, Any]
    n_train: int
    n_val: int
    n_test: int
    success_rate_train: float
    failures_train: dict[str, int]
    train_sim_s: float
    total_sim_s: float
    val_mae: float
    test_mae: float
    leaves: int
    depth: int
    table_bytes: int
    feature_names: list[str]
    resolution: float
    clamp: bool
    learner_version: str
    data_sha256: dict[str, str]   # babble CSV header + the rows used, per data set
    fit_sha256: str               # the committed table's fit input (provenance.fit_digest)
    table_sha256: str
    config: dict[str, Any] = field(default_factory=dict)
    model_path: str = ""
    plot_path: str = ""


def ensure_data(path: Path, world: str, action: str, n: int, seed: int, cfg: LearnConfig,
                progress: bool, fresh: bool) -> BabbleData:
    """Episodes 0..n-1 of the babble file `path` (babbled or continued as needed)."""
    babble_to_csv(path, world, action, n, seed, processes=cfg.workers, progress=progress,
                  fresh=fresh)
    data = read_babble_csv(path)
    if len(data) < n:
        raise RuntimeError(f"{path}: {len(data)} episodes after babbling {n}")
    return data.head(n)


def test_size(n_train: int) -> int:
    """Table I's test set: n/3 episodes."""
    return max(10, int(round(n_train / 3)))


def learn(world: str, action: str, seed: int, cfg: LearnConfig, models_dir: Path,
          data_dir: Path, plot_dir: Path | None, progress: bool = True, fresh: bool = False,
          paper_mae: float | None = None, log: Callable[[str], None] = print) -> LearnResult:
    """Babble in rounds until the validation MAE stabilises; write the model, sidecar and plot."""
    cfg.check()
    cfg = cfg.for_model(world, action)
    names = list(action_type(action).feature_names)
    files = data_files(data_dir, world, action)
    val = ensure_data(files["val"], world, action, cfg.n_val, seed + 1, cfg, progress, fresh)
    Xv, yv = xy(val)
    rounds: list[RoundResult] = []
    stop = f"max_rounds ({cfg.max_rounds}) reached"
    train = val  # replaced in the first round
    for r in range(1, cfg.max_rounds + 1):
        n = cfg.round_size(r)
        train = ensure_data(files["train"], world, action, n, seed, cfg, progress,
                        fresh and r == 1)
        X, y = xy(train)
        scores = [mae(fit(X, y, p, names).predict(Xv), yv) for p in cfg.candidates]
        best = int(np.argmin(scores))
        rounds.append(RoundResult(n, int(len(y)), scores[best], scores, best))
        log(f"{world}/{action} round {r}: n={n} ({len(y)} successful), validation MAE "
            f"{scores[best]:.4f} s (" + ", ".join(f"{s:.4f}" for s in scores) + ")")
        if r >= cfg.min_rounds and len(rounds) > cfg.patience:
            rel = [(a.val_mae - b.val_mae) / a.val_mae if a.val_mae > 0 else 0.0
                   for a, b in zip(rounds[-cfg.patience - 1:-1], rounds[-cfg.patience:])]
            if all(x < cfg.rel_tol for x in rel):
                stop = (f"validation MAE improved " + ", ".join(f"{100 * x:.1f}" for x in rel)
                        + f" % (< {100 * cfg.rel_tol:g} %) in the last {cfg.patience} round(s)")
                break
    last = rounds[-1]
    params = dict(cfg.candidates[last.best])
    X, y = xy(train)
    model_train = fit(X, y, params, names)
    # Table I: a separate test set of n/3 episodes from a fresh seed, never used above
    n_test = test_size(last.n_train)
    test = ensure_data(files["test"], world, action, n_test, seed + 2, cfg, progress, fresh)
    Xt, yt = xy(test)
    test_mae = mae(model_train.predict(Xt), yt)
    # the committed model: training + validation episodes
    X_fit, y_fit = np.vstack([X, Xv]), np.concatenate([y, yv])
    final = fit(X_fit, y_fit, params, names)
    # the model's resolution: the validation MAE measured above, exactly as the sidecar has it
    resolution = table_resolution(last.val_mae)
    data = final.to_table(name=action, clamp=True, resolution=resolution)
    ModelTable(data, f"{world}-{action}")  # the C loader must accept it before it is written
    models_dir = Path(models_dir)
    models_dir.mkdir(parents=True, exist_ok=True)
    model_path = models_dir / f"{world}-{action}.sgmt"
    fails: dict[str, int] = {}
    for f, ok in zip(train.failure, train.success):
        if not ok:
            fails[f] = fails.get(f, 0) + 1
    res = LearnResult(
        world=world, action=action, seed=seed, rounds=rounds, stop_reason=stop,
        learner={"class": "subgoal.learn.ModelTreeRegressor", **learner_params(final)},
        n_train=last.n_train, n_val=cfg.n_val, n_test=n_test,
        success_rate_train=float(np.mean(train.success)),
        failures_train=dict(sorted(fails.items())),
        train_sim_s=train.sim_seconds,
        total_sim_s=train.sim_seconds + val.sim_seconds + test.sim_seconds,
        val_mae=last.val_mae, test_mae=test_mae, leaves=int(final.n_leaves_),
        depth=int(final.depth_), table_bytes=len(data), feature_names=names,
        resolution=resolution, clamp=True, learner_version=LEARNER_VERSION,
        data_sha256={"train": csv_digest(files["train"], last.n_train),
                     "val": csv_digest(files["val"], cfg.n_val),
                     "test": csv_digest(files["test"], n_test)},
        fit_sha256=fit_digest(X_fit, y_fit), table_sha256=sha256_hex(data),
        config={k: v for k, v in asdict(cfg).items() if k != "workers"},
        model_path=str(model_path))
    if plot_dir is not None:
        plot_dir = Path(plot_dir)
        plot_dir.mkdir(parents=True, exist_ok=True)
        res.plot_path = str(plot_dir / f"{world}-{action}.png")
        learning_curve_figure(res, Path(res.plot_path), paper_mae)
    atomic_write_text(models_dir / f"{world}-{action}.json", sidecar_json(res))
    atomic_write_bytes(model_path, data)
    log(f"wrote {model_path} ({len(data)} bytes, {res.leaves} leaves): n={res.n_train}, "
        f"validation MAE {res.val_mae:.4f} s, test MAE {test_mae:.4f} s on {len(yt)} of "
        f"{n_test} episodes; stop: {stop}")
    return res


def table_resolution(val_mae: float) -> float:
    """The resolution a learned table carries: its validation MAE rounded as the sidecar writes
    it (so table and sidecar agree to the bit); 0 if the MAE is not a finite number >= 0."""
    r = _round_floats(float(val_mae))
    return r if r is not None and r >= 0.0 else 0.0


def sidecar_json(res: LearnResult) -> str:
    d = asdict(res)
    d.pop("model_path")
    d.pop("plot_path")
    d["sampler_version"] = sampler_version(res.world)
    d["target"] = "duration"
    d["test_seed"] = res.seed + 2
    d["val_seed"] = res.seed + 1
    return json.dumps(_round_floats(d), indent=1, sort_keys=True) + "\n"


def _round_floats(o: Any) -> Any:
    if isinstance(o, float):
        return float(f"{o:.10g}") if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _round_floats(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_round_floats(v) for v in o]
    return o


def read_sidecar(path: Path) -> dict[str, Any]:
    try:
        d = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file (run `subgoal learn` or `make models`)") \
            from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}:{exc.lineno}:{exc.colno}: not JSON ({exc.msg})") from None
    for key in ("world", "action", "seed", "n_train", "learner", "test_mae"):
        if key not in d:
            raise ValueError(f"{path}: missing field {key!r}; not a model sidecar")
    return d


def learning_curve_figure(res: LearnResult, path: Path, paper_mae: float | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ns = [r.n_train for r in res.rounds]
    n_cand = len(res.rounds[0].val_mae_per_candidate)
    cands = res.config["candidates"]
    varying = [k for k in cands[0] if any(c.get(k) != cands[0][k] for c in cands)]
    for c in range(n_cand):
        label = ", ".join(f"{k}={cands[c][k]}" for k in varying) or "the one setting"
        ax.plot(ns, [r.val_mae_per_candidate[c] for r in res.rounds], "o-", lw=1, ms=3,
                label=f"validation MAE ({label})")
    ax.plot([res.n_train], [res.test_mae], "k*", ms=10,
            label=f"test MAE {res.test_mae:.3f} s (n/3 = {res.n_test}, fresh seed)")
    if paper_mae is not None:
        ax.axhline(paper_mae, color="tab:red", ls="--", lw=1, label=f"paper {paper_mae:.2f} s")
    ax.set_xscale("log")
    ax.set_xticks(ns)
    ax.set_xticks([], minor=True)
    ax.set_xticklabels([str(n) for n in ns])
    ax.set_xlabel("training episodes n")
    ax.set_ylabel("MAE of the duration [s]")
    ax.set_title(f"{res.world} {res.action}: learning curve")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def hmm(seconds: float) -> str:
    """Simulated time as h:mm (as the paper's Table I)."""
    m = int(round(seconds / 60.0))
    return f"{m // 60}:{m % 60:02d}"
