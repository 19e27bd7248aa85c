"""ExtendStrategy: NSGA-II's children that are a front member plus one step."""

import numpy as np
import pytest

optuna = pytest.importorskip("optuna")

from optuna.trial import create_trial  # noqa: E402

from topofind.search.samplers import ExtendStrategy, genome_from_params, genome_space, params_from_genome  # noqa: E402

ALPHABET = ["G", "J", "K"]
SPACE = genome_space(ALPHABET, 3)


def trial(genome, values, violation=0.0):
    t = create_trial(params=params_from_genome(genome), distributions=SPACE, values=values)
    t.set_constraint("violation", violation)
    return t


FRONT = trial([("G", 0.1, "orbit"), ("-", 0.2, "site"), ("-", 0.3, "site")], [1.0, 2.0])
FULL = trial([("J", 0.4, "site"), ("K", 0.5, "orbit"), ("G", 0.6, "site")], [2.0, 1.0])
DOMINATED = trial([("K", 0.7, "site"), ("-", 0.8, "site"), ("-", 0.9, "site")], [3.0, 3.0])
INFEASIBLE = trial([("G", 0.9, "site"), ("-", 0.1, "site"), ("-", 0.1, "site")], [0.0, 0.0], violation=1.0)


def children(population, n=200, share=1.0, default=None):
    strategy = ExtendStrategy(default, share, np.random.default_rng(1), ALPHABET)
    return [genome_from_params(strategy(None, SPACE, population), 3) for _ in range(n)]


def test_a_child_is_a_front_member_with_one_gene_drawn_anew():
    parents = {id(t): genome_from_params(t.params, 3) for t in (FRONT, FULL)}
    seen = set()
    for child in children([FRONT, FULL, DOMINATED, INFEASIBLE]):
        diffs = {k: [i for i in range(3) if child[i] != g[i]] for k, g in parents.items()}
        near = [k for k, d in diffs.items() if len(d) <= 1]
        assert near, f"{child} is one gene from no front member"
        for k in near:
            if k == id(FRONT) and diffs[k]:
                assert diffs[k] == [1] and child[1][0] in ALPHABET  # the step after its last one
        seen.update(near)
    assert seen == set(parents)  # both front members are drawn; the dominated and infeasible never


def test_a_full_genome_gets_one_random_gene_replaced():
    genome = genome_from_params(FULL.params, 3)
    where = set()
    for child in children([FULL]):
        diff = [i for i in range(3) if child[i] != genome[i]]
        assert len(diff) <= 1
        where.update(diff)
    assert where == {0, 1, 2}


def test_the_other_children_are_the_default_strategy_s():
    calls = []

    def default(study, space, population):
        calls.append(len(population))
        return params_from_genome([("K", 0.5, "site")] * 3)

    out = children([FRONT, FULL], n=400, share=0.25, default=default)
    assert 0.65 < len(calls) / 400 < 0.85 and out.count([("K", 0.5, "site")] * 3) == len(calls)
    assert children([FRONT], n=20, share=0.0, default=default) == [[("K", 0.5, "site")] * 3] * 20


def test_with_no_feasible_member_any_parent_is_drawn():
    child = children([INFEASIBLE], n=1)[0]
    assert child[0] == ("G", 0.9, "site") and child[1][0] in ALPHABET
