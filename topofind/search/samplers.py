"""The optimiser: Optuna's samplers and storage, driven by ask and tell.

Optuna won the comparison with pymoo on this problem (``bench/bench_search.py --compare``; the
figures are in docs/search.md): its NSGA-II and TPE samplers take the genome's categorical rule genes
as categories (pymoo's NSGA-II needs them encoded as numbers), it handles constraint violations in
both samplers, and its storages make a run resumable (a journal file in DIR) and shareable
between machines (an RDB URL, PostgreSQL) with no code of ours. pymoo keeps the whole algorithm
in memory. The journal file is the default because SQLite costs a transaction per attribute
(``bench/profile_search.py`` prints the three storages' time per trial).

Resuming gives the run an uninterrupted one would have: each batch is asked of a sampler seeded
by (seed, trials done so far), and the samplers keep no other state than the storage's trials;
the trials of a batch that was in flight are evaluated again with the parameters they were
asked with.

Examples
--------
>>> space = genome_space(["G", "J"], 2)
>>> sorted(space)
['rule_0', 'rule_1', 'scope_0', 'scope_1', 'site_0', 'site_1']
>>> genome_from_params({"rule_0": "G", "site_0": 0.25, "scope_0": "orbit", "rule_1": "-", "site_1": 0.5,
...                     "scope_1": "site"}, 2)
[('G', 0.25, 'orbit'), ('-', 0.5, 'site')]
"""

from __future__ import annotations

from topofind.errors import InputError

from .genome import OFF, SCOPES, gene

__all__ = ["SAMPLERS", "ExtendStrategy", "feasible_front", "genome_space", "genome_from_params", "params_from_genome", "make_sampler", "open_storage",
           "journal_storage", "require_optuna", "seed_generation"]

SAMPLERS = ("nsga2", "tpe", "random")


def require_optuna():
    try:
        import optuna
    except ImportError:
        raise InputError("topofind search needs Optuna: pip install 'topofind[search]'") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def genome_space(alphabet, max_steps: int) -> dict:
    """Optuna distributions of a genome: per step a rule (or off), a site number in [0, 1) and a
    scope (the orbit's first site, or the whole orbit)."""
    from optuna.distributions import CategoricalDistribution, FloatDistribution

    space = {}
    for i in range(max_steps):
        space[f"rule_{i}"] = CategoricalDistribution([OFF, *alphabet])
        space[f"site_{i}"] = FloatDistribution(0.0, 1.0)
        space[f"scope_{i}"] = CategoricalDistribution(list(SCOPES))
    return space


def genome_from_params(params: dict, max_steps: int) -> list:
    return [(params[f"rule_{i}"], min(float(params[f"site_{i}"]), 1.0 - 1e-12), params.get(f"scope_{i}", "site"))
            for i in range(max_steps)]


def params_from_genome(genome) -> dict:
    out = {}
    for i, g in enumerate(genome):
        out[f"rule_{i}"], out[f"site_{i}"], out[f"scope_{i}"] = gene(g)
    return out


def make_sampler(kind: str, seed: int, population: int, extend: float = 0.0, alphabet=(), screen=None):
    """A sampler seeded for one batch (``seed`` mixes the run's seed and the trials done).

    ``extend``: for NSGA-II, the share of children that are a parent of the current front plus
    one step of ``alphabet`` (`ExtendStrategy`); the others are NSGA-II's crossover and mutation.
    ``screen``: for NSGA-II, a function of that child generation strategy (and the seed) that returns the one
    to use (`topofind.search.screening.ScreenStrategy`: the best of several children).
    """
    optuna = require_optuna()
    if kind == "nsga2":
        if extend <= 0.0 and screen is None:
            return optuna.samplers.NSGAIISampler(population_size=population, seed=seed)
        import warnings

        import numpy as np
        from optuna.samplers._lazy_random_state import LazyRandomState
        from optuna.samplers.nsgaii import UniformCrossover
        from optuna.samplers.nsgaii._child_generation_strategy import NSGAIIChildGenerationStrategy

        # NSGAIISampler's own default strategy, with its default settings
        strategy = NSGAIIChildGenerationStrategy(crossover=UniformCrossover(0.5), crossover_prob=0.9, swapping_prob=0.5,
                                                 rng=LazyRandomState(seed))
        if extend > 0.0:
            strategy = ExtendStrategy(strategy, extend, np.random.default_rng(seed), alphabet)
        if screen is not None:
            strategy = screen(strategy, seed)
        with warnings.catch_warnings():  # the argument is marked experimental
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            return optuna.samplers.NSGAIISampler(population_size=population, seed=seed,
                                                 child_generation_strategy=strategy)
    if kind == "tpe":
        return optuna.samplers.TPESampler(seed=seed, constant_liar=True,
                                          n_startup_trials=min(10, population), multivariate=True)
    if kind == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    raise InputError(f"--sampler {kind!r}: expected one of {', '.join(SAMPLERS)}")


class ExtendStrategy:
    """NSGA-II's children, a share of them a front member plus one step (a local move).

    NSGA-II's uniform crossover swaps genes between two parents, but a gene's site number means
    an orbit of the mesh its earlier genes made: a child mixes two designs' steps on meshes
    neither made, far from both parents. Here, with probability ``share``, the child is instead
    a parent drawn from the parent population's non-dominated feasible members (all of it when
    none is feasible) with one gene drawn anew: the first off gene after its last step (a
    step appended), or a random gene when none is off. The new gene's rule, site number and
    scope are drawn uniformly. Otherwise ``default`` (NSGA-II's own strategy) makes the child.

    Examples
    --------
    >>> import numpy as np
    >>> from optuna.trial import create_trial
    >>> space = genome_space(["G", "J"], 3)
    >>> parent = create_trial(params=params_from_genome([("G", 0.1, "orbit"), ("-", 0.0), ("-", 0.0)]),
    ...                       distributions=space, values=[1.0, 2.0])
    >>> child = ExtendStrategy(None, 1.0, np.random.default_rng(0), ["G", "J"])(None, space, [parent])
    >>> genome = genome_from_params(child, 3)
    >>> genome[0], genome[1][0] in ("G", "J"), genome[2][0]
    (('G', 0.1, 'orbit'), True, '-')
    """

    def __init__(self, default, share: float, rng, alphabet):
        self.default, self.share, self.rng, self.alphabet = default, float(share), rng, list(alphabet)

    def __call__(self, study, search_space, parent_population) -> dict:
        if self.rng.random() >= self.share or not self.alphabet:
            return self.default(study, search_space, parent_population)
        front = feasible_front(parent_population)
        parent = front[int(self.rng.integers(len(front)))]
        params = {name: parent.params[name] for name in search_space}
        steps = sum(1 for name in search_space if name.startswith("rule_"))
        rules = [params[f"rule_{i}"] for i in range(steps)]
        last = max((i for i, r in enumerate(rules) if r != OFF), default=-1)
        i = last + 1 if last + 1 < steps else int(self.rng.integers(steps))
        params[f"rule_{i}"] = self.alphabet[int(self.rng.integers(len(self.alphabet)))]
        params[f"site_{i}"] = float(self.rng.random())
        params[f"scope_{i}"] = SCOPES[int(self.rng.integers(len(SCOPES)))]
        return params


def feasible_front(population) -> list:
    """The trials of ``population`` that are feasible and that no feasible one dominates (all of
    them when none is feasible)."""
    from .pareto import non_dominated

    ok = [t for t in population if t.values is not None and all(v <= 0.0 for v in t.constraints.values())]
    if not ok:
        return list(population)
    return [ok[i] for i in non_dominated([t.values for t in ok])]


def seed_generation(kind: str) -> dict:
    """System attributes that put a told seed trial in NSGA-II's first generation.

    Optuna's NSGA-II draws its parents only from trials that carry its generation key; a trial
    added with ``add_trial`` has none, so without this the study's designs would be in the
    storage but never bred from (the sampler's first generation would be random genomes only).
    With it, generation 0 is the seeds and the first batch asked, and generation 1's parents are
    chosen among both. The other samplers read every complete trial: nothing to add.

    >>> seed_generation("nsga2")
    {'NSGAIISampler:generation': 0}
    >>> seed_generation("tpe")
    {}
    """
    if kind != "nsga2":
        return {}
    optuna = require_optuna()
    return {optuna.samplers.NSGAIISampler._get_generation_key(): 0}


def journal_storage(path):
    """Optuna's journal file storage at ``path`` (the default in DIR: appends one line per
    change, so a trial costs milliseconds where SQLite costs a transaction per attribute; a
    killed run loses at most the line being written, and the next run replays the file)."""
    optuna = require_optuna()
    from optuna.storages.journal import JournalFileBackend

    return optuna.storages.JournalStorage(JournalFileBackend(str(path)))


def open_storage(url: str):
    """An Optuna RDB storage; InputError when the URL cannot be opened."""
    optuna = require_optuna()
    try:
        return optuna.storages.RDBStorage(url)
    except ImportError as exc:
        raise InputError(f"--storage {url}: needs a database driver that is not installed ({exc})") from None
    except Exception as exc:  # noqa: BLE001 - SQLAlchemy's errors: a bad URL, an unreachable server
        first = str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__
        raise InputError(f"--storage {url}: cannot open the storage ({first})") from None
