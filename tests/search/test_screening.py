"""Surrogate screening: each NSGA-II child the best of several candidates judged on the coarse mesh."""

from types import SimpleNamespace

import numpy as np
import pytest

from support import relabelled

optuna = pytest.importorskip("optuna")

from topofind.engine.examples import topology_0  # noqa: E402
from topofind.engine.library import builtin_library  # noqa: E402
from topofind.search.genome import SiteMemo, decode  # noqa: E402
from topofind.search.loop import _candidate  # noqa: E402
from topofind.search.samplers import genome_from_params, genome_space, params_from_genome  # noqa: E402
from topofind.search.screening import (  # noqa: E402
    MIN_TRAINING,
    GaussianProcess,
    ScreenStrategy,
    coarse_features,
    one_step_extensions,
)

LIBRARY = builtin_library()
SPACE = genome_space(["G", "J"], 2)
START = topology_0()
OFF = params_from_genome([("-", 0.0, "site"), ("-", 0.0, "site")])
G_ORBIT = params_from_genome([("G", 0.0, "orbit"), ("-", 0.0, "site")])
J_SITE = params_from_genome([("J", 0.0, "site"), ("-", 0.0, "site")])


def certificate_of(params):
    """The certificate the search's records carry (`loop._candidate`'s)."""
    d = decode(START, genome_from_params(params, 2), LIBRARY)
    return _candidate("x", d, "search")["certificate"]


def plan(max_faces=None):
    return SimpleNamespace(start=START, library=LIBRARY, config=SimpleNamespace(max_steps=2, max_faces=max_faces),
                           study=SimpleNamespace(rules_dirs=()), rules_digest="", alphabet=["G", "J"])


def fake_study(records):
    """What the strategy reads of Optuna's study: the completed trials' records."""
    trials = [SimpleNamespace(user_attrs={"record": r}) for r in records]
    return SimpleNamespace(get_trials=lambda deepcopy, states: trials, user_attrs={})


def training(n=MIN_TRAINING):
    """Designs whose two objectives both grow with their one feature (lower is better)."""
    return [{"certificate": f"c{i}", "status": "ok", "values": [2.0 + i, 2.0 + i], "origin": "study"} for i in range(n)]


def strategy(draws, x_of, records, max_faces=None):
    """A strategy over a fixed list of proposals, with the feature ``x_of[certificate]``."""
    it = iter(draws)
    feats = {f"c{i}": np.array([2.0 + i]) for i in range(len(records))}
    feats.update({certificate_of(p): np.array([x]) for p, x in x_of})
    s = ScreenStrategy(lambda study, space, parents: dict(next(it)), len(draws), plan(max_faces), SiteMemo(),
                       lambda rec: feats[rec["certificate"]])
    return s, fake_study(records)


def test_the_features_are_counts_and_layout_of_topology_0():
    x = coarse_features(START)
    assert x[0] == pytest.approx(np.log(12))  # 12 faces
    assert x[1] == 0 and x[3] == 4 and x[5] == 4  # no pole; 4 interior valence-5, 4 boundary valence-2
    assert x.shape == (13,) and np.all(np.isfinite(x))


@pytest.mark.parametrize("reflect", [False, True])
def test_the_features_do_not_depend_on_the_numbering_or_orientation(reflect):
    mesh = decode(START, [("G", 0.0, "orbit"), ("J", 0.5, "site")], LIBRARY).mesh
    assert np.allclose(coarse_features(relabelled(mesh, 3, reflect)), coarse_features(mesh))


def test_the_gaussian_process_interpolates_and_is_unsure_far_away():
    X = np.linspace(0, 1, 12)[:, None]
    gp = GaussianProcess().fit(X, 3 * X[:, 0])
    mean, sd = gp.predict(np.array([[0.5], [4.0]]))
    assert mean[0] == pytest.approx(1.5, abs=0.1)
    assert sd[1] > 5 * sd[0]


def test_the_child_is_the_candidate_the_model_expects_to_improve_the_front():
    # the model learns that both objectives grow with the feature: x = 0.5 beats the whole front
    for draws in ([J_SITE, G_ORBIT], [G_ORBIT, J_SITE]):
        s, study = strategy(draws, [(G_ORBIT, 9.0), (J_SITE, 0.5)], training())
        assert s(study, SPACE, []) == J_SITE


def test_a_known_topology_is_passed_over_however_good():
    records = training() + [{"certificate": certificate_of(J_SITE), "status": "ok", "values": [9.0, 9.0],
                             "origin": "search"}]
    s, study = strategy([J_SITE, G_ORBIT], [(G_ORBIT, 9.0), (J_SITE, 0.5)], records)
    assert s(study, SPACE, []) == G_ORBIT
    assert {k: s.stats[k] for k in ("decoded", "known", "children")} == {"decoded": 2, "known": 1, "children": 1}


def test_two_children_of_a_generation_are_not_the_same_topology():
    s, study = strategy([J_SITE, G_ORBIT, J_SITE, OFF], [(G_ORBIT, 9.0), (J_SITE, 0.5), (OFF, 8.0)], training())
    s.k = 2
    assert s(study, SPACE, []) == J_SITE
    assert s(study, SPACE, []) == OFF  # J again is this generation's first child: passed over


def test_a_candidate_over_max_faces_is_passed_over():
    s, study = strategy([G_ORBIT, J_SITE], [(G_ORBIT, 0.1), (J_SITE, 9.0)], training(), max_faces=12)
    assert s(study, SPACE, []) == J_SITE  # G at the corners makes 16 faces


def test_without_enough_designs_the_first_new_candidate_wins():
    s, study = strategy([G_ORBIT, J_SITE], [(G_ORBIT, 9.0), (J_SITE, 0.5)], training(MIN_TRAINING - 1))
    assert s(study, SPACE, []) == G_ORBIT


def test_genes_left_to_mutation_are_drawn_so_the_candidate_is_whole():
    partial = {k: v for k, v in J_SITE.items() if k not in ("rule_1", "site_1")}
    s, study = strategy([partial], [], training(0))
    child = s(study, SPACE, [])
    assert set(child) == set(SPACE) and child["rule_0"] == "J"




# ---------------------------------------------------------------- probing: the geometry of the shortlist

def probed_strategy(draws, x_of, rows, batch=1, shortlist=2):
    """A probing strategy over fixed proposals; ``rows[certificate]`` is the geometry a probe
    gives (S exact, the other metrics equal to it); a row with folds is an invalid geometry."""
    s, study = strategy(draws, x_of, geometry_training())
    s.plan.config.objectives = ("S", "M2")
    s.probe, s.shortlist, s.batch = probes(rows), shortlist, batch
    return s, study


def geometry_training():
    """`training`, with the metrics of the geometry the designs' records carry (S is the first objective)."""
    return [dict(r, metrics=dict.fromkeys(("C", "S", "L", "L_relative"), r["values"][0])) for r in training(12)]


def probes(rows):
    def probe(shortlist):
        probe.asked.append([d.certificate for _, d in shortlist])
        out = []
        for _, d in shortlist:
            s_value, folds = rows[d.certificate]
            out.append({"status": "ok", "counts": {"inverted_faces": folds},
                        "metrics": dict.fromkeys(("C", "S", "L", "L_relative"), s_value)})
        return out

    probe.asked = []
    return probe


def test_a_probed_candidate_whose_geometry_folds_is_never_the_child():
    # the coarse model ranks J first, G second, OFF last; J's geometry folds
    rows = {certificate_of(J_SITE): (0.5, 3), certificate_of(G_ORBIT): (1.0, 0), certificate_of(OFF): (0.1, 0)}
    s, study = probed_strategy([J_SITE, G_ORBIT, OFF], [(J_SITE, 0.5), (G_ORBIT, 1.0), (OFF, 9.0)], rows)
    assert s(study, SPACE, []) == G_ORBIT
    assert s.probe.asked == [[certificate_of(J_SITE), certificate_of(G_ORBIT)]]  # the shortlist, not OFF
    assert (s.stats["probed"], s.stats["probes_invalid"]) == (2, 1)


def test_the_probe_s_exact_objective_overrules_the_coarse_model():
    # the coarse model expects J to be best; its geometry says S = 50 (beyond the reference), G's 1.5
    rows = {certificate_of(J_SITE): (50.0, 0), certificate_of(G_ORBIT): (1.5, 0)}
    s, study = probed_strategy([J_SITE, G_ORBIT], [(J_SITE, 0.5), (G_ORBIT, 1.0)], rows)
    assert s(study, SPACE, []) == G_ORBIT
    # S, which the geometry gives, is exact (no spread); M2 is estimated, optimistically
    probed = [((p, s.decode(p)), row) for p, row in zip([J_SITE, G_ORBIT], probes(rows)([(p, s.decode(p)) for p in
                                                                                      (J_SITE, G_ORBIT)]))]
    lows, means = s._refined(study, probed)
    assert lows[:, 0].tolist() == means[:, 0].tolist() == [50.0, 1.5]
    assert np.all(lows[:, 1] < means[:, 1])


def test_a_probed_generation_is_chosen_at_once_and_served_in_order():
    rows = {certificate_of(p): (v, 0) for p, v in ((J_SITE, 0.5), (G_ORBIT, 1.0), (OFF, 1.2))}
    s, study = probed_strategy([J_SITE, G_ORBIT, OFF, J_SITE], [(J_SITE, 0.5), (G_ORBIT, 1.0), (OFF, 1.2)], rows,
                               batch=2)
    s.k = 2
    first, second = s(study, SPACE, []), s(study, SPACE, [])
    assert len(s.probe.asked) == 1 and s.stats["decoded"] == 4  # one probe, every draw made by the first call
    assert {first["rule_0"], second["rule_0"]} <= {"J", "G", "-"} and first != second


def test_when_every_probe_folds_the_child_is_the_best_candidate_not_probed():
    rows = {certificate_of(J_SITE): (0.5, 2), certificate_of(G_ORBIT): (1.0, 2)}
    s, study = probed_strategy([J_SITE, G_ORBIT, OFF], [(J_SITE, 0.5), (G_ORBIT, 1.0), (OFF, 9.0)], rows)
    assert s(study, SPACE, []) == OFF


# ------------------------------------------------ neighbours: the front's one-step extensions, all of them

def neighbour_strategy(neighbours=2):
    """A probing strategy over G and J, two steps, whose one feature is the number of faces (fewer
    is better, as the training designs say)."""
    records = [{"certificate": f"c{i}", "status": "ok", "values": [10.0 + 5 * i, 10.0 + 5 * i], "origin": "study"}
               for i in range(12)]
    known = {f"c{i}": np.array([10.0 + 5 * i]) for i in range(12)}
    s = ScreenStrategy(None, 0, plan(), SiteMemo(), lambda rec: known[rec["certificate"]], neighbours=neighbours,
                       expand=lambda members: [extensions(m) for m in members])
    s.plan.alphabet = ["G", "J"]
    s._model = s._fit(fake_study(records))
    return s


def extensions(params):
    """`one_step_extensions` over G and J, with the face count as the one feature."""
    return [(p, c, np.array([np.exp(x[0])])) for p, c, x in one_step_extensions(START, (), "", ["G", "J"], 2, None, params)]


def member(params):
    return SimpleNamespace(params=params, values=[1.0, 1.0], constraints={})


def test_a_design_s_neighbourhood_is_every_rule_at_every_orbit_of_its_mesh():
    hood = one_step_extensions(START, (), "", ["G", "J"], 2, None, G_ORBIT)
    mesh = decode(START, genome_from_params(G_ORBIT, 2), LIBRARY).mesh
    memo = SiteMemo()
    every = [{**G_ORBIT, "rule_1": r, "site_1": (i + 0.5) / len(memo(mesh, LIBRARY[r])), "scope_1": scope}
             for r in ("G", "J") for i, o in enumerate(memo(mesh, LIBRARY[r]))
             for scope in (("orbit", "site") if len(o) > 1 else ("orbit",))]
    # each topology once, made by the first extension that makes it
    firsts = {}
    for p in every:
        firsts.setdefault(certificate_of(p), p)
    assert len(firsts) < len(every)  # a symmetric orbit's first site often makes the orbit's topology
    assert [(c, p) for p, c, _ in hood] == list(firsts.items())
    assert all(p["rule_0"] == "G" and p["rule_1"] in ("G", "J") for p, _, _ in hood)
    # each is the design its genome decodes to from the start, with that design's features
    assert all(cert == certificate_of(p) for p, cert, _ in hood)
    assert all(np.array_equal(x, coarse_features(decode(START, genome_from_params(p, 2), LIBRARY).mesh))
               for p, _, x in hood[:5])
    # every orbit's topology is in it
    brute = {certificate_of({**G_ORBIT, "rule_1": r, "site_1": (i + 0.5) / len(memo(mesh, LIBRARY[r])),
                             "scope_1": "orbit"})
             for r in ("G", "J") for i in range(len(memo(mesh, LIBRARY[r])))}
    assert brute <= {cert for _, cert, _ in hood}
    # a genome with no off gene after its last step has no one-step extension; max_faces holds
    full = {**G_ORBIT, "rule_1": "J", "site_1": 0.0, "scope_1": "site"}
    assert one_step_extensions(START, (), "", ["G", "J"], 2, None, full) == []
    small = one_step_extensions(START, (), "", ["G", "J"], 2, 30, G_ORBIT)
    assert 0 < len(small) < len(hood)
    assert all(decode(START, genome_from_params(p, 2), LIBRARY).mesh.number_of_faces() <= 30 for p, _, _ in small)


def test_the_neighbours_probed_are_the_model_s_best_and_none_is_known():
    s = neighbour_strategy(neighbours=2)
    faces = {c: x[0] for _, c, x in extensions(G_ORBIT)}
    fewest = min(faces, key=faces.get)
    picked = s._neighbour_shortlist(SPACE, [member(G_ORBIT)], set())
    assert len(picked) == 2 and picked[0][1].certificate == fewest
    assert picked[0][1].certificate != picked[1][1].certificate
    assert s.stats["neighbours"] == len(extensions(G_ORBIT))
    # decoded once a search: the next generation asks for no new neighbourhood
    s.expand = None
    assert len(s._neighbour_shortlist(SPACE, [member(G_ORBIT)], set())) == 2
    # a topology already evaluated is never a neighbour to probe
    again = neighbour_strategy(neighbours=2)._neighbour_shortlist(SPACE, [member(G_ORBIT)], {fewest})
    assert fewest not in {d.certificate for _, d in again}
