"""The search loop: seeds, then batches asked of the sampler, evaluated, told; resumable.

`prepare` checks everything before anything is written (objectives, alphabet, the budget, the
seeds' sequences, a storage URL given); `search` runs the loop and writes the outputs
(`topofind.search.outputs`). Trials live in Optuna's storage (a journal file, DIR/search.journal,
by default; an RDB URL with ``--storage``): each
trial keeps its record (sequence with sites, every step's fate, certificate, metrics, status) as
user attributes, so a second run resumes from the storage and the stage cache.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from topofind.engine.canonical import certificate
from topofind.errors import InputError

from .config import COUNT_OBJECTIVES
from .evaluate import Evaluator
from .genome import Decoded, SiteMemo, decode, genome_of_sequence, lizard_string
from .pareto import hypervolume, non_dominated, normaliser
from .samplers import (
    genome_from_params,
    genome_space,
    journal_storage,
    make_sampler,
    open_storage,
    params_from_genome,
    require_optuna,
    seed_generation,
)
from .screening import FeatureCache, ScreenStrategy, one_step_extensions

__all__ = ["Plan", "prepare", "search", "SearchOutcome", "front_of", "study_objectives"]


def study_objectives(study) -> list[str]:
    """The objectives a study computes: its metrics (C, S, L, L_relative and any other metric the
    study lists, by name), a mass per support condition, and the coarse mesh's counts."""
    return list(dict.fromkeys(["C", "S", "L", "L_relative", *study.metric_names, *COUNT_OBJECTIVES]))


@dataclass
class Plan:
    """A checked search: the study, its settings and what the loop needs."""

    study: object
    config: object
    alphabet: list
    library: dict
    start: object
    seeds: list  # (design name, sequence, coarse mesh)
    storage_url: str | None
    sampler: str
    seed: int
    budget: int
    quick: bool
    rules_digest: str = ""

    @property
    def study_name(self) -> str:
        """The search's name in the storage: a run resumes the one with the same settings (the
        genome's space, its alphabet and number of steps, is part of it)."""
        import hashlib

        space = hashlib.blake2b(f"{','.join(self.alphabet)}|{self.config.max_steps}".encode(), digest_size=3).hexdigest()
        extend = f"-extend{self.config.extend:g}" if self.config.extend else ""
        extend += f"-screen{self.config.screen}" if self.config.screen else ""
        extend += f"-probe{self.config.probe}" if self.config.probing else ""
        extend += f"-neighbours{self.config.neighbours}" if self.config.probing and self.config.neighbours else ""
        return f"{self.study.name}-{'-'.join(self.config.objectives)}-{self.sampler}{extend}-seed{self.seed}-{space}" + \
            ("-quick" if self.quick else "")


def prepare(study, config, *, sampler="nsga2", seed=0, budget=200, quick=True, storage=None) -> Plan:
    """Check the search; raise InputError (nothing written) on what cannot run."""
    from topofind.engine.runner import Runner
    from topofind.exploration.cache import content_hash
    from topofind.exploration.pipeline import rule_library
    from topofind.exploration.run import _rule_digests, start_topology

    config = config.for_sampler(sampler)
    if not isinstance(budget, int) or isinstance(budget, bool) or budget < 1:
        raise InputError(f"--budget must be a positive number of evaluations, got {budget!r}")
    known = study_objectives(study)
    for o in config.objectives:
        if o not in known:
            raise InputError(f"{config.path}: objective {o!r} is not computed by the study "
                             f"(known: {', '.join(known)})")
    digest = content_hash(_rule_digests(study))
    library = rule_library(study.rules_dirs, digest)
    alphabet = list(config.alphabet or sorted(library))
    for r in alphabet:
        if lizard_string(r) is not None:
            _check_lizard(config, r)
        elif r not in library:
            raise InputError(f"{config.path}: [search] alphabet: unknown rule '{r}' (known: {', '.join(sorted(library))}, "
                             "or a lizard string L[letters])")
    if config.extend and sampler != "nsga2":
        raise InputError(f"{config.path}: [search] extend = {config.extend:g} shapes NSGA-II's children; "
                         f"the sampler is {sampler}")
    if config.screen and sampler != "nsga2":
        raise InputError(f"{config.path}: [search] screen = {config.screen} chooses NSGA-II's children; "
                         f"the sampler is {sampler}")
    if (config.probe or 0) > 1 and not config.screen:
        raise InputError(f"{config.path}: [search] probe = {config.probe} probes the screened candidates of NSGA-II's "
                         f"children; the search is not screened ({'screen = 0' if sampler == 'nsga2' else sampler})")
    if config.neighbours and not config.probing:
        raise InputError(f"{config.path}: [search] neighbours = {config.neighbours} are probed beside NSGA-II's "
                         "screened children; this search does not probe (that needs NSGA-II, screen > 0 and probe > 1)")
    if storage is not None:
        open_storage(storage)
    start, _ = start_topology(study)
    seeds = []
    if config.seed_with_study:
        runner = Runner(library)
        for d in study.designs:
            mesh = start.copy()
            try:
                report = runner.run(mesh, d.sequence) if d.sequence else None
            except InputError as exc:
                raise InputError(f"{study.path}: seed design {d.name}: {exc}") from None
            if report is not None and report.stop_reason != "completed":
                raise InputError(f"{study.path}: seed design {d.name}: {d.sequence!r} does not apply: {report.message}")
            seeds.append((d.name, d.sequence, mesh))
    return Plan(study, config, alphabet, library, start, seeds, storage, sampler, seed, budget, quick, digest)


def _check_lizard(config, entry: str) -> None:
    """Refuse an alphabet entry ``L[letters]`` with an unknown letter, or that changes nothing."""
    from topofind.engine.lizard import check_string

    letters = lizard_string(entry)
    try:
        check_string(letters)
    except InputError as exc:
        raise InputError(f"{config.path}: [search] alphabet: {entry}: {str(exc).splitlines()[0]}") from None
    if "d" not in letters and letters.count("a") < 2:
        raise InputError(f"{config.path}: [search] alphabet: {entry} adds no strip (that takes two letters 'a') "
                         "and deletes none")


@dataclass
class SearchOutcome:
    """The trials (in evaluation order), the front's indices, the normaliser's baseline, the
    hypervolume after each evaluation and the files written."""

    trials: list
    front: list
    baseline: list
    history: list = field(default_factory=list)
    files: dict = field(default_factory=dict)
    seconds: float = 0.0
    stages: dict = field(default_factory=dict)
    resumed: int = 0
    screening: dict = field(default_factory=dict)  # candidates decoded, known ones passed over, children, seconds

    @property
    def front_trials(self) -> list:
        return [self.trials[i] for i in self.front]


def front_of(trials) -> list[int]:
    """Indices of the feasible, non-duplicate trials that no other one dominates."""
    ok = [i for i, t in enumerate(trials) if t["values"] is not None and t["status"] == "ok" and not t.get("duplicate_of")]
    keep = non_dominated([trials[i]["values"] for i in ok])
    return [ok[k] for k in keep]


def hypervolume_history(trials, baseline) -> list[float]:
    """The normalised hypervolume of the feasible trials after each evaluation."""
    if not baseline:
        return [0.0] * len(trials)
    scale, ref = normaliser(baseline)
    out, pts = [], []
    for t in trials:
        if t["values"] is not None and t["status"] == "ok":
            pts.append(t["values"])
        out.append(hypervolume(scale(pts), ref) if pts else 0.0)
    return out


def _baseline(trials) -> list:
    seeds = [t["values"] for t in trials if t["origin"] == "study" and t["values"] is not None]
    return seeds or [t["values"] for t in trials if t["values"] is not None]


def _candidate(name, d, origin, genome=None) -> dict:
    """An evaluator's candidate from a decoded design ``d`` (its exact certificate, equal exactly
    when the topologies are: a cache hit is the same design)."""
    return {"name": name, "origin": origin, "sequence": d.sequence, "genome": genome, "steps": d.steps,
            "certificate": d.certificate, "counts": d.counts, "mesh": d.mesh}


def _design_candidate(name, sequence, mesh, origin, genome=None) -> dict:
    """An evaluator's candidate from a sequence and the mesh it makes (its certificate computed here)."""
    return _candidate(name, Decoded(sequence, [], mesh, certificate(mesh)), origin, genome)


def _restore(plan, evaluator, ostudy, memo) -> list[dict]:
    """The trials already in the storage (a resumed run), in evaluation order; the certificate
    cache learns them again."""
    optuna = require_optuna()
    done = []
    for t in ostudy.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)):
        rec = t.user_attrs.get("record")
        if rec is None:
            continue
        done.append(rec)
    for rec in ostudy.user_attrs.get("extra_records", []):
        done.append(rec)
    done.sort(key=lambda r: r["order"])
    for rec in done:  # a resumed record keeps its certificate: the cache needs no replay
        if rec.get("duplicate_of") is None:
            evaluator.remember(rec)
    return done


def _violation(rec) -> float:
    return rec["violation"] if rec["values"] is not None else max(rec["violation"], 1.0)


def _tell(ostudy, trial, rec, k: int) -> None:
    values = rec["values"] if rec["values"] is not None else [1e12] * k  # infeasible: the violation decides
    trial.set_constraint("violation", _violation(rec))
    trial.set_user_attr("record", rec)
    ostudy.tell(trial, values)


def search(plan: Plan, output, executor, *, progress=None, run_study=None) -> SearchOutcome:
    """Run (or resume) the search of ``plan`` into ``output``; write the outputs."""
    from .outputs import write_outputs

    optuna = require_optuna()
    t0 = time.perf_counter()
    folder = Path(output)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"output folder {folder}: {exc.strerror or exc}") from None
    storage = open_storage(plan.storage_url) if plan.storage_url else journal_storage(folder / "search.journal")
    config = plan.config
    k = len(config.objectives)
    ostudy = optuna.create_study(study_name=plan.study_name, storage=storage, directions=["minimize"] * k,
                                 load_if_exists=True)
    space = genome_space(plan.alphabet, config.max_steps)
    memo = SiteMemo()
    evaluator = Evaluator(plan.study, config.objectives, folder, executor, quick=plan.quick,
                          max_faces=config.max_faces, two_colourable=config.two_colourable,
                          run_study=run_study, start=plan.start)
    trials = _restore(plan, evaluator, ostudy, memo)
    resumed = len(trials)
    screens: list = []  # the batch's strategy (make_sampler makes one per batch)
    screening = dict.fromkeys(("decoded", "known", "children", "probed", "probes_invalid", "neighbours", "seconds"), 0)
    features = FeatureCache(plan) if config.screen else None
    batch = [0]  # the size of the batch being asked
    hoods: dict = {}  # the front members' one-step neighbourhoods, decoded once (ScreenStrategy)

    def screen(draw, seed):
        screens[:] = [ScreenStrategy(draw, config.screen, plan, memo, features, seed, probe=probe,
                                     shortlist=config.probe or 0, batch=batch[0], neighbours=config.neighbours or 0,
                                     hoods=hoods, expand=expand)]
        return screens[0]

    def expand(members):  # the front members' neighbourhoods, one task each, on the worker pool
        fixed = (plan.start, tuple(plan.study.rules_dirs), plan.rules_digest, plan.alphabet, config.max_steps,
                 config.max_faces)
        return [f.result() for f in [executor.submit(one_step_extensions, *fixed, m) for m in members]]

    def probe(shortlist):  # the probes' geometry needs a name and the sequence only
        return evaluator.probe([{"name": f"probe-{d.certificate[:16]}", "sequence": d.sequence} for _, d in shortlist])

    def report(batch):
        trials.extend(batch)
        if progress is not None:
            base = _baseline(trials)
            front = front_of(trials)
            hv = hypervolume_history([trials[i] for i in front], base)[-1] if front and base else 0.0
            progress(len(trials), plan.budget, len(front), hv)

    if plan.seeds and not ostudy.user_attrs.get("seeded"):
        _seed(plan, evaluator, ostudy, space, memo, report, len(trials))
    # the batch a stopped run was asking or evaluating: asked again below, trial by trial
    in_flight = ostudy.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,))
    while len(trials) < plan.budget:
        n = batch[0] = min(config.population, plan.budget - len(trials))
        ostudy.sampler = make_sampler(plan.sampler, plan.seed * 1_000_003 + len(trials), config.population,
                                      config.extend, plan.alphabet, screen if config.screen else None)
        asked = [_reask(ostudy, t, space) for t in in_flight] + [ostudy.ask(space) for _ in range(n - len(in_flight))]
        in_flight = []
        _batch(plan, evaluator, ostudy, asked, memo, report, len(trials), screens[0] if screens else None, features)
        if screens:  # its counts kept, its candidates' meshes let go
            for k, v in screens.pop().stats.items():
                screening[k] += v
    baseline = _baseline(trials)
    outcome = SearchOutcome(trials, front_of(trials), baseline, hypervolume_history(trials, baseline),
                            stages=dict(evaluator.stages), resumed=resumed,
                            screening=screening)
    outcome.files = write_outputs(plan, folder, outcome)
    outcome.seconds = time.perf_counter() - t0
    return outcome


def _reask(ostudy, frozen, space):
    """A trial that a stopped run asked (RUNNING in the storage), as a live trial with every gene.

    The batch's sampler is the one the stopped run asked it of (the same seed), so it makes the
    same child again: a trial keeps the genes it was given, and one the run stopped in the middle
    of asking (a screened child takes seconds) gets them now. The batch then goes on as the
    stopped run's would have.
    """
    import optuna
    from optuna.distributions import CategoricalDistribution

    trial = optuna.trial.Trial(ostudy, frozen._trial_id)  # the sampler makes the child here
    for name, dist in space.items():
        if isinstance(dist, CategoricalDistribution):
            trial.suggest_categorical(name, dist.choices)
        else:
            trial.suggest_float(name, dist.low, dist.high)
    return trial


def _seed(plan, evaluator, ostudy, space, memo, report, order: int) -> None:
    """Evaluate the study's own designs; those a genome can express are told to the sampler."""
    from optuna.trial import create_trial

    cands = []
    for name, sequence, mesh in plan.seeds:
        genome = genome_of_sequence(plan.start, sequence, plan.library, plan.config.max_steps, memo)
        if genome is not None and any(g[0] not in plan.alphabet and g[0] != "-" for g in genome):
            genome = None
        cands.append(_design_candidate(f"study-{name}", sequence, mesh, "study", genome))
    records = evaluator.evaluate(cands)
    extra = []
    for i, rec in enumerate(records):
        rec["order"] = order + i
        if rec["genome"] is None:
            extra.append(rec)
            continue
        values = rec["values"] if rec["values"] is not None else [1e12] * len(plan.config.objectives)
        ostudy.add_trial(create_trial(params=params_from_genome(rec["genome"]), distributions=space, values=values,
                                      user_attrs={"record": rec},
                                      system_attrs={"constraints:violation": _violation(rec),
                                                    **seed_generation(plan.sampler)}))
    ostudy.set_user_attr("extra_records", extra)
    ostudy.set_user_attr("seeded", True)
    report(records)


def _batch(plan, evaluator, ostudy, asked, memo, report, order: int, screen=None, features=None) -> None:
    cands = []
    for trial in asked:
        genome = genome_from_params(trial.params, plan.config.max_steps)
        d = screen.decode(trial.params) if screen is not None else decode(plan.start, genome, plan.library, memo)
        if features is not None:
            features.add(d.certificate, d.mesh)
        cands.append(_candidate(f"t{trial.number:04d}", d, "search", genome))
    records = evaluator.evaluate(cands)
    for i, (trial, rec) in enumerate(zip(asked, records)):
        rec["order"] = order + i
        rec["genome"] = [list(g) for g in rec["genome"]]
        _tell(ostudy, trial, rec, len(plan.config.objectives))
    report(records)
