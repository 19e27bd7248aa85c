"""Surrogate screening: NSGA-II's children chosen among many by a model of the coarse mesh.

An evaluation (geometry, then sizing per support condition) takes seconds; decoding a genome
into its coarse mesh takes milliseconds. So each child of a generation is the best of ``k``
candidates that NSGA-II's own child generation proposes (with `ExtendStrategy`'s local moves,
if asked), judged on their coarse meshes, before anything is evaluated:

* a candidate whose topology was evaluated already (its certificate is known), or that another
  child of the generation already is, or that breaks ``max_faces``, is passed over: it would cost
  an evaluation and teach nothing;
* the others are ranked by a Gaussian-process model per objective, fitted to the evaluated
  designs on `coarse_features` (singularity census, strips, and the coarse layout's face
  skewness, area spread and where the singularities sit): the hypervolume the candidate's
  optimistic point (mean less one standard deviation, per objective) adds to the front of the
  designs evaluated and of the children picked so far (at their mean, a "kriging believer"),
  normalised by the study's own designs as the goal is. A candidate that adds nothing is ranked
  by how far it is from adding something.

With fewer than `MIN_TRAINING` evaluated designs, the first new candidate wins (the duplicates
are still passed over). The strategy keeps no state beyond one generation: a resumed search
makes the same choices.

Examples
--------
>>> from topofind.engine.examples import topology_0
>>> x = coarse_features(topology_0())
>>> x.shape, int(round(x[5]))  # 4 boundary singularities of valence 2
((13,), 4)
"""

from __future__ import annotations

import math
import time

import numpy as np

from .evaluate import geometry_violation
from .genome import OFF, Decoded, decode, lizard_string
from .pareto import hypervolume_gains, non_dominated, normaliser
from .samplers import feasible_front, genome_from_params
from .sites import SiteMemo

__all__ = ["coarse_features", "one_step_extensions", "GaussianProcess", "ObjectiveModel", "ScreenStrategy", "FeatureCache",
           "MIN_TRAINING"]

#: evaluated designs the model needs before it ranks candidates
MIN_TRAINING = 8
#: the optimism of a candidate's point: its mean less this many standard deviations
OPTIMISM = 1.0
#: the geometry stage's metrics, which the refined model of probed candidates sees
GEOMETRY_METRICS = ("C", "S", "L", "L_relative")


def coarse_features(mesh) -> np.ndarray:
    """What the model knows of a design: numbers read off its coarse mesh.

    ``[log faces, poles, interior singularities of valence 3, 5 and 6 or more, boundary ones of
    valence 2 and 4 or more, log strips, mean and max skewness of the coarse quads in plan,
    coefficient of variation of their areas, mean and least distance of the singularities from
    the centroid]``.
    """
    from topofind.engine.strips import collect_strips
    from topofind.engine.topology import singularities, singularity_census

    census = singularity_census(mesh)
    inner, edge = census["interior"], census["boundary"]
    counts = [math.log(mesh.number_of_faces()), len(mesh.poles()), inner.get(3, 0), inner.get(5, 0),
              sum(n for k, n in inner.items() if k >= 6), edge.get(2, 0), sum(n for k, n in edge.items() if k >= 4),
              math.log(max(1, len(collect_strips(mesh))))]
    keys = list(mesh.vertices())
    row = {v: i for i, v in enumerate(keys)}
    P = np.array([mesh.xyz(v)[:2] for v in keys], float)
    quads = [c for c in (mesh.face_corners(f) for f in mesh.faces()) if len(set(c)) == 4]
    if quads:
        Q = P[np.array([[row[v] for v in c] for c in quads])]  # (F, 4, 2)
        ahead, behind = np.roll(Q, -1, axis=1) - Q, np.roll(Q, 1, axis=1) - Q
        cos = (ahead * behind).sum(2) / (np.linalg.norm(ahead, axis=2) * np.linalg.norm(behind, axis=2) + 1e-12)
        angles = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        skew = np.maximum(angles.max(1) - 90.0, 90.0 - angles.min(1)) / 90.0
        x, y = Q[..., 0], Q[..., 1]
        area = 0.5 * np.abs((x * np.roll(y, -1, axis=1) - y * np.roll(x, -1, axis=1)).sum(1))
        layout = [skew.mean(), skew.max(), area.std() / max(area.mean(), 1e-12)]
    else:
        layout = [0.0, 0.0, 0.0]
    where = [row[v] for v in singularities(mesh)]
    radius = np.linalg.norm(P[where] - P.mean(0), axis=1) if where else np.zeros(1)
    return np.array([*counts, *layout, radius.mean(), radius.min()], float)


_MEMO = SiteMemo()  # a worker's site orbits, kept between its tasks


def one_step_extensions(start, rules_dirs, rules_digest, alphabet, max_steps, max_faces, params) -> list:
    """Every one-step extension of the design of genome ``params``: the off gene after its last
    step set to each rule of ``alphabet`` at each of the rule's site orbits on the design's mesh,
    the whole orbit (and its first site alone, when the orbit has more than one), none over
    ``max_faces``. As ``(params, certificate, coarse features)``, a topology once (the first
    extension that makes it); none when every gene is used.

    A pure function of its arguments (the rules by their folders and digest), so that a worker
    process runs it: decoding costs milliseconds a design, and a large front member has a
    thousand neighbours.

    >>> from topofind.engine.examples import topology_0
    >>> from topofind.search.samplers import params_from_genome
    >>> hood = one_step_extensions(topology_0(), (), "", ["J"], 2, None, params_from_genome([("-", 0.0), ("-", 0.0)]))
    >>> sorted({p["rule_0"] for p, _, _ in hood}), len(hood) > 1
    (['J'], True)
    """
    from topofind.exploration.pipeline import rule_library

    library = rule_library(tuple(rules_dirs), rules_digest)
    genome = genome_from_params(params, max_steps)
    at = max((i for i, g in enumerate(genome) if g[0] != OFF), default=-1) + 1
    if at >= max_steps:
        return []
    d = decode(start, genome, library, _MEMO)
    prefix = Decoded(d.sequence, d.steps[:at], d.mesh, d.certificate)
    hood, seen = [], set()  # about half the extensions repeat a topology (a symmetric orbit's sites)
    for rule in alphabet:
        orbits = _MEMO.lizard(d.mesh) if lizard_string(rule) is not None else _MEMO(d.mesh, library[rule])
        for i, orbit in enumerate(orbits):
            for scope in ("orbit", "site") if len(orbit) > 1 else ("orbit",):
                child = {**params, f"rule_{at}": rule, f"site_{at}": (i + 0.5) / len(orbits), f"scope_{at}": scope}
                n = decode(start, genome_from_params(child, max_steps), library, _MEMO, prefix=prefix)
                if n.certificate in seen or (max_faces is not None and n.mesh.number_of_faces() > max_faces):
                    continue
                seen.add(n.certificate)
                hood.append((child, n.certificate, coarse_features(n.mesh)))
    return hood


class GaussianProcess:
    """A Gaussian process with a squared-exponential kernel on standardised features and targets.

    Its length scale and noise are the pair of a small grid with the largest marginal likelihood.

    >>> rng = np.random.default_rng(0)
    >>> X = rng.random((30, 2)); y = np.sin(3 * X[:, 0]) + X[:, 1]
    >>> gp = GaussianProcess().fit(X, y)
    >>> mean, sd = gp.predict(X[:3])
    >>> bool(np.all(np.abs(mean - y[:3]) < 0.2)), bool(np.all(sd > 0))
    (True, True)
    """

    LENGTHS = (0.5, 1.0, 2.0, 3.0, 5.0)
    NOISES = (0.01, 0.05, 0.1, 0.2)

    def fit(self, X, y) -> "GaussianProcess":
        from scipy.linalg import cho_factor, cho_solve
        from scipy.spatial.distance import cdist

        X, y = np.asarray(X, float), np.asarray(y, float)
        self.mx, self.sx = X.mean(0), X.std(0) + 1e-9
        self.my, self.sy = y.mean(), y.std() + 1e-12
        self.Z, t = (X - self.mx) / self.sx, (y - self.my) / self.sy
        D = cdist(self.Z, self.Z, "sqeuclidean")
        best = None
        for ell in self.LENGTHS:
            for noise in self.NOISES:
                K = np.exp(-D / (2 * ell * ell)) + noise * np.eye(len(t))
                c = cho_factor(K, lower=True)
                alpha = cho_solve(c, t)
                evidence = -0.5 * t @ alpha - np.log(np.diag(c[0])).sum()
                if best is None or evidence > best[0]:
                    best = (evidence, ell, noise, c, alpha)
        _, self.ell, self.noise, self._chol, self._alpha = best
        return self

    def predict(self, X) -> tuple[np.ndarray, np.ndarray]:
        """Mean and standard deviation at ``X``, in the targets' units."""
        from scipy.linalg import cho_solve
        from scipy.spatial.distance import cdist

        Z = (np.asarray(X, float) - self.mx) / self.sx
        k = np.exp(-cdist(Z, self.Z, "sqeuclidean") / (2 * self.ell * self.ell))
        mean = k @ self._alpha
        var = np.maximum(1.0 + self.noise - np.einsum("ij,ji->i", k, cho_solve(self._chol, k.T)), 1e-12)
        return self.my + self.sy * mean, self.sy * np.sqrt(var)


class ObjectiveModel:
    """A `GaussianProcess` of one objective, on a log scale when every value is positive (masses
    and skewness are, and spread over decades).

    >>> X = np.linspace(0, 1, 10)[:, None]
    >>> low, mean = ObjectiveModel(X, 1.0 + X[:, 0]).points(X[:2])
    >>> bool(np.all(low < mean)), bool(abs(mean[0] - 1.0) < 0.1)
    (True, True)
    """

    def __init__(self, X, y):
        y = np.asarray(y, float)
        self.log = bool(np.all(y > 0))
        self.gp = GaussianProcess().fit(X, np.log(y) if self.log else y)

    def points(self, X) -> tuple[np.ndarray, np.ndarray]:
        """The optimistic value (the mean less `OPTIMISM` standard deviations) and the mean at ``X``."""
        mu, sd = self.gp.predict(X)
        low = mu - OPTIMISM * sd
        return (np.exp(low), np.exp(mu)) if self.log else (low, mu)


def _training(study, features_of, geometry=()):
    """The evaluated designs' features and values, the certificates seen, and the study's own.
    With ``geometry`` (metric names), each design's features end with those of its metrics."""
    from optuna.trial import TrialState

    X, Y, seen, baseline = [], [], set(), []
    records = [t.user_attrs.get("record") for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))]
    records += list(study.user_attrs.get("extra_records", []))
    for rec in records:
        if not rec:
            continue
        seen.add(rec["certificate"])
        if rec.get("status") != "ok" or rec.get("values") is None or rec.get("duplicate_of"):
            continue
        x = features_of(rec)
        X.append(np.concatenate([x, _geometry_row(rec["metrics"])]) if geometry else x)
        Y.append(rec["values"])
        if rec.get("origin") == "study":
            baseline.append(rec["values"])
    return np.array(X, float), np.array(Y, float), seen, baseline


def _geometry_row(metrics) -> np.ndarray:
    """The geometry's metrics as features (a missing one as 0)."""
    return np.array([float(metrics.get(k) or 0.0) for k in GEOMETRY_METRICS])


class ScreenStrategy:
    """A child generation strategy of NSGA-II: the best of ``k`` children of ``draw``.

    ``draw(study, search_space, parents) -> params`` proposes a child (NSGA-II's strategy);
    ``plan`` gives the start topology, library and constraints; ``memo`` the site memo;
    ``features_of(record) -> array`` the features of an evaluated design (cached by the search).
    ``stats`` counts the candidates decoded, the known ones passed over, the children, and the
    seconds the strategy took (decoding, certificates, the model).
    """

    def __init__(self, draw, k: int, plan, memo, features_of, seed: int = 0, probe=None, shortlist: int = 0,
                 batch: int = 0, neighbours: int = 0, hoods: dict | None = None, expand=None):
        self.draw, self.k, self.plan, self.memo, self.features_of = draw, int(k), plan, memo, features_of
        self.rng = np.random.default_rng(seed)
        self.probe, self.shortlist, self.batch = probe, int(shortlist), int(batch)
        self.neighbours = int(neighbours)
        self.hoods = hoods if hoods is not None else {}  # a front member's parameters -> its neighbourhood
        if expand is not None:
            self.expand = expand
        self.picked: list[tuple[str, np.ndarray]] = []  # this generation's children: certificate, mean point
        self.decoded: dict = {}  # the candidates' decodings, by their parameters
        self.queue: list[dict] = []  # the generation's children chosen at once (probing)
        self.stats = {"decoded": 0, "known": 0, "children": 0, "probed": 0, "probes_invalid": 0, "neighbours": 0,
                      "seconds": 0.0}
        self._model = None

    def __call__(self, study, search_space, parent_population) -> dict:
        t0 = time.perf_counter()
        # Optuna hands a generation's first ask its parents in selection order, every later ask
        # (and a resumed run's first) in trial order: the trial order always, so that a run
        # resumed in the middle of asking draws as the uninterrupted one did
        parent_population = sorted(parent_population, key=lambda t: t.number)
        try:
            return self._child(study, search_space, parent_population)
        finally:
            self.stats["seconds"] += time.perf_counter() - t0

    def _child(self, study, search_space, parent_population) -> dict:
        if self._model is None:
            self._model = self._fit(study)
        self.stats["children"] += 1
        if self._probing():
            if not self.queue:
                self.queue = self._generation(study, search_space, parent_population)
            if self.queue:
                return self.queue.pop(0)
        seen = self._model["seen"] | {c for c, _ in self.picked}
        pool, fallback = self._pool(study, search_space, parent_population, seen)
        if not pool:
            return fallback
        i, mean = 0, None  # without a model, the first new candidate
        if self._model["gps"] is not None:
            score, means = self._scores(self._optimistic(pool))
            i = int(np.argmax(score))
            mean = means[i]
        self.picked.append((pool[i][1].certificate, mean))
        return pool[i][0]

    def _probing(self) -> bool:
        return self.probe is not None and self.shortlist > 1 and self.batch > 0 and self._model["gps"] is not None

    def _pool(self, study, search_space, parent_population, seen) -> tuple[list, dict]:
        """``k`` candidates drawn, less those passed over (``seen`` grows with the others); and the
        first drawn, the child when every one is passed over."""
        pool, fallback = [], None
        for _ in range(self.k):
            params = self._complete(self.draw(study, search_space, parent_population), search_space)
            d = self.decode(params)
            fallback = fallback or params
            self.stats["decoded"] += 1
            faces = d.counts["faces"]
            if d.certificate in seen or (self.plan.config.max_faces is not None and faces > self.plan.config.max_faces):
                self.stats["known"] += 1
                continue
            seen.add(d.certificate)
            pool.append((params, d))
        return pool, fallback

    def _generation(self, study, search_space, parent_population) -> list[dict]:
        """The batch's children at once. Per child, the ``shortlist`` best of its ``k`` candidates
        by the coarse model are probed (their geometry stage run, cached for their evaluation);
        then the children are picked among the valid probes, by the objectives the geometry gives
        exactly and a model that also sees the geometry's metrics for the others. Should fewer
        probes be valid than children are needed, the others are each slot's best candidate not
        probed (or its first drawn)."""
        seen = self._model["seen"] | {c for c, _ in self.picked}
        short, spare = [], []
        for _ in range(self.batch):
            pool, fallback = self._pool(study, search_space, parent_population, seen)
            if not pool:
                spare.append(fallback)
                continue
            score, means = self._scores(self._optimistic(pool))
            order = np.argsort(-score, kind="stable")
            self.picked.append((pool[order[0]][1].certificate, means[order[0]]))  # the next slot's pick aims elsewhere
            short += [pool[i] for i in order[: self.shortlist]]
            spare.append(pool[order[self.shortlist]][0] if len(order) > self.shortlist else fallback)
        short += self._neighbour_shortlist(search_space, parent_population, seen)
        rows = self.probe(short)
        valid = [(c, row) for c, row in zip(short, rows) if geometry_violation(row) is None]
        self.stats["probed"] += len(short)
        self.stats["probes_invalid"] += len(short) - len(valid)
        self.picked, children = [], []
        if valid:
            lows, means = self._refined(study, valid)
            left = list(range(len(valid)))
            while left and len(children) < self.batch:
                score, _ = self._scores((lows[left], means[left]))
                k = left.pop(int(np.argmax(score)))
                self.picked.append((valid[k][0][1].certificate, means[k]))
                children.append(valid[k][0][0])
        return children + spare[: self.batch - len(children)]

    def _neighbour_shortlist(self, search_space, parent_population, seen) -> list:
        """The ``neighbours`` most promising one-step extensions of the parents' front, by the
        coarse model, picked one after the other as the slots' children are (each aims where the
        ones before do not), as ``(params, decoding)``; none already in ``seen`` (which grows).
        The front members' neighbourhoods (`one_step_extensions`) are decoded once per search
        (``hoods``), those of new members together, by ``expand``."""
        if self.neighbours <= 0:
            return []
        members = [{name: t.params[name] for name in search_space} for t in feasible_front(parent_population)]
        keys = [tuple(sorted(m.items())) for m in members]
        new = [(k, m) for k, m in dict(zip(keys, members)).items() if k not in self.hoods]
        for (k, _), hood in zip(new, self.expand([m for _, m in new]) if new else []):
            self.hoods[k] = hood
            self.stats["neighbours"] += len(hood)
        hood, known = [], set(seen)
        for k in keys:
            for params, cert, x in self.hoods[k]:
                if cert not in known:  # a topology once
                    known.add(cert)
                    hood.append((params, cert, x))
        if not hood:
            return []
        lows, means = self._coarse_points(np.array([x for _, _, x in hood]))
        score, _ = self._scores((lows, means))
        left = list(np.argsort(-score, kind="stable")[: 10 * self.neighbours])  # the greedy picks look no further
        out = []
        while left and len(out) < self.neighbours:
            score, _ = self._scores((lows[left], means[left]))
            i = left.pop(int(np.argmax(score)))
            params, cert, _ = hood[i]
            seen.add(cert)
            self.picked.append((cert, means[i]))
            out.append((params, self.decode(params)))
        return out

    def expand(self, members: list[dict]) -> list[list]:
        """`one_step_extensions` of each of ``members`` (parameters), in this process (the search
        gives its worker pool instead)."""
        plan = self.plan
        return [one_step_extensions(plan.start, plan.study.rules_dirs, plan.rules_digest, plan.alphabet,
                                    plan.config.max_steps, plan.config.max_faces, m) for m in members]

    def _refined(self, study, probed) -> tuple[np.ndarray, np.ndarray]:
        """Optimistic and mean points of probed candidates ``((params, decoding), row)``: an
        objective the geometry gives (C, S, L, L_relative, the counts) exactly, the others by a
        Gaussian process on the coarse features and the geometry's metrics."""
        from topofind.metrics.topology import HIGHER_IS_BETTER

        objectives = self.plan.config.objectives
        X, Y = _training(study, self.features_of, GEOMETRY_METRICS)[:2]
        Xp = np.array([np.concatenate([self.features_of({"certificate": d.certificate, "mesh": d.mesh}),
                                       _geometry_row(row["metrics"])]) for (_, d), row in probed])
        lows, means = np.empty((len(probed), len(objectives))), np.empty((len(probed), len(objectives)))
        for j, o in enumerate(objectives):
            exact = [row["metrics"].get(o) for _, row in probed]
            if all(v is not None for v in exact):
                v = np.array(exact, float)
                lows[:, j] = means[:, j] = -v if o in HIGHER_IS_BETTER else v
                continue
            lows[:, j], means[:, j] = ObjectiveModel(X, Y[:, j]).points(Xp)
        return lows, means

    def _complete(self, params: dict, search_space) -> dict:
        """The child with the genes NSGA-II leaves to mutation drawn here, uniformly (Optuna would
        draw them after the strategy; the candidate must be whole to be judged)."""
        from optuna.distributions import CategoricalDistribution

        params = dict(params)
        for name, dist in search_space.items():
            if name not in params:
                if isinstance(dist, CategoricalDistribution):
                    params[name] = dist.choices[int(self.rng.integers(len(dist.choices)))]
                else:
                    params[name] = float(self.rng.uniform(dist.low, dist.high))
        return params

    def decode(self, params):
        """The genome's decoding (its certificate is the one the search's records carry), decoded
        once: the search evaluates the children the strategy decoded."""
        key = tuple(sorted(params.items()))
        d = self.decoded.get(key)
        if d is None:
            d = self.decoded[key] = decode(self.plan.start, genome_from_params(params, self.plan.config.max_steps),
                                           self.plan.library, self.memo)
        return d

    def _fit(self, study) -> dict:
        X, Y, seen, baseline = _training(study, self.features_of)
        model = {"seen": seen, "gps": None}
        if len(X) < MIN_TRAINING:
            return model
        model["gps"] = [ObjectiveModel(X, Y[:, j]) for j in range(Y.shape[1])]
        model["scale"], model["ref"] = normaliser(baseline if baseline else Y)
        model["front"] = Y[non_dominated(Y)]
        return model

    def _optimistic(self, pool) -> tuple[np.ndarray, np.ndarray]:
        """The coarse model's optimistic and mean points of the candidates of ``pool``."""
        return self._coarse_points(np.array([self.features_of({"certificate": d.certificate, "mesh": d.mesh})
                                             for _, d in pool]))

    def _coarse_points(self, X) -> tuple[np.ndarray, np.ndarray]:
        """The coarse model's optimistic and mean points at the features ``X``."""
        lows, means = zip(*(model.points(X) for model in self._model["gps"]))
        return np.array(lows).T, np.array(means).T

    def _scores(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Each candidate's score from its optimistic point: the hypervolume it adds to the front
        of the evaluated designs and the children picked so far (at their means), or, when it adds
        nothing, how far it is from adding something (the least, over the front, of its largest
        excess), negated. Returns the scores and the mean points."""
        lows, means = points
        m = self._model
        front = np.vstack([m["front"], *[p[None] for _, p in self.picked if p is not None]])
        scale, ref = m["scale"], m["ref"]
        F = scale(front)
        L = scale(lows)
        gain = hypervolume_gains(L, F, ref)
        shortfall = np.min(np.max(L[:, None, :] - F[None, :, :], axis=2), axis=1)
        return np.where(gain > 0, gain, -np.maximum(shortfall, 0.0) - 1e-12), means


class FeatureCache:
    """`coarse_features` by certificate; a design known only by its record is rebuilt from its
    sequence with sites on the start topology (a resumed search's trials)."""

    def __init__(self, plan):
        self.plan, self.known = plan, {}

    def add(self, certificate: str, mesh) -> None:
        if certificate not in self.known:
            self.known[certificate] = coarse_features(mesh)

    def __call__(self, record) -> np.ndarray:
        certificate = record["certificate"]
        x = self.known.get(certificate)
        if x is None:
            mesh = record.get("mesh")
            if mesh is None:
                from topofind.engine.runner import Runner

                mesh = self.plan.start.copy()
                if record.get("sequence"):
                    Runner(self.plan.library).run(mesh, record["sequence"])
            x = self.known[certificate] = coarse_features(mesh)
        return x
