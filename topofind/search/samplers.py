"""The optimiser: Optuna's samplers and storage, driven by ask and tell.

Optuna won the comparison with pymoo on this problem (``bench/bench_search.py --compare``; the
figures are in the README): its NSGA-II and TPE samplers take the genome's categorical rule genes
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

__all__ = ["SAMPLERS", "genome_space", "genome_from_params", "params_from_genome", "make_sampler", "open_storage",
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


def make_sampler(kind: str, seed: int, population: int):
    """A sampler seeded for one batch (``seed`` mixes the run's seed and the trials done)."""
    optuna = require_optuna()
    if kind == "nsga2":
        return optuna.samplers.NSGAIISampler(population_size=population, seed=seed)
    if kind == "tpe":
        return optuna.samplers.TPESampler(seed=seed, constant_liar=True,
                                          n_startup_trials=min(10, population), multivariate=True)
    if kind == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    raise InputError(f"--sampler {kind!r}: expected one of {', '.join(SAMPLERS)}")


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
