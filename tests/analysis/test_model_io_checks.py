"""A sized design's frame model carries what sizing checked (load cases, combinations, limits):
it round-trips exactly, is checked as sizing checks it, and a malformed one is refused by key."""

import numpy as np
import pytest

from topofind.analysis.frame import FrameModel
from topofind.analysis.loads import paper_load_cases
from topofind.analysis.model_io import (
    DesignChecks,
    evaluate_design_checks,
    frame_model_to_dict,
    parse_design_checks,
    parse_frame_model,
)
from topofind.analysis.sections import CHS, S355
from topofind.analysis.sizing import DesignProblem, Limits, support_conditions
from topofind.errors import InputError
from topofind.examples.domes import dome_grid


def sized_dome():
    nodes, elements, faces, boundary = dome_grid(4, span=12.0, rise=2.0)
    supports = support_conditions(boundary)
    cases = paper_load_cases(nodes, faces)
    model = FrameModel(nodes, elements, CHS(0.2, 0.01), S355, supports=supports)
    return model, DesignChecks(cases, 0.05), DesignProblem(nodes, elements, supports=supports, t=0.01, cases=cases,
                                                            limits=Limits(deflection=0.05))


def test_the_checks_round_trip_and_reproduce_the_sizing_evaluation():
    model, checks, problem = sized_dome()
    data = frame_model_to_dict(model, checks)
    back = parse_design_checks(data, parse_frame_model(data))
    assert np.array_equal(back.cases.nodal, checks.cases.nodal)
    assert np.array_equal(back.cases.combinations, checks.cases.combinations)
    assert back.cases.combination_names == checks.cases.combination_names and back.deflection_limit == 0.05
    ours, sizing = evaluate_design_checks(parse_frame_model(data), back), problem.evaluate(0.2)
    assert (ours.deflection, ours.utilisation, ours.buckling_factor) == \
        (sizing.deflection, sizing.utilisation, sizing.buckling_factor)
    assert parse_design_checks(frame_model_to_dict(model), model) is None  # a plain model has none


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.pop("combinations"), "missing combinations"),
    (lambda d: d["combinations"].append({"name": "X1", "factors": {}}), "named SLS... or ULS..."),
    (lambda d: d["combinations"][0]["factors"].update({"snow": 1.0}), "'snow': expected a load case"),
    (lambda d: d["load_cases"][1]["loads"].append([999, 0, 0, -1, 0, 0, 0]), "unknown node 999"),
    (lambda d: d["checks"].update({"deflection_limit": -1}), "checks.deflection_limit"),
    (lambda d: d["load_cases"][0].update({"colour": "red"}), "unknown key 'load_cases[0].colour'"),
])
def test_malformed_checks_are_refused_by_key(edit, message):
    model, checks, _ = sized_dome()
    data = frame_model_to_dict(model, checks)
    edit(data)
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace(".", r"\.")):
        parse_design_checks(data, parse_frame_model(data), "f.json")
