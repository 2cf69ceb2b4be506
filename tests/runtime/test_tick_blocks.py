"""A rate group's tick travels as one packed TickBlock; its records are the node ticks it packed."""

from __future__ import annotations

import math

import numpy as np

from sculptor.cbla.engine import TickResult
from sculptor.contracts.blocks import BlockLayout, TickBlock
from sculptor.contracts.ticks import ENGINE_CODES, FIELDS, FLAG, INT, RESULT_FIELDS, TickRecord

# three nodes: a light (one sensor, actions 0..1), a fin with two sensors whose actions span
# 0.2..0.6 (level = (a - 0.2) / 0.4), and a prescribed node with one sensor
LAYOUT = BlockLayout(("c.light", "c.fin", "c.rule"), (1, 2, 1), (0.0, 0.2, 0.0), (1.0, 2.5, 1.0))


def _result(prediction, best, error, explored=False, idle=False):
    return TickResult(action=np.array([0.4]), prediction=np.array(prediction), error=error, region=3, regions=5,
                      action_value=0.0125, best_action=np.array(best), epsilon=0.3, explored=explored,
                      relative_action_value=1.5, m_max=0.9, idle=idle, error_region=2)


def test_a_block_unpacks_into_the_records_of_its_node_ticks():
    sensors = np.array([0.1, 0.2, 0.3, 0.4])
    results = [_result([0.5], [0.7], 0.02), _result([0.6, 0.8], [0.9], None, explored=True, idle=True), None]
    block = TickBlock.pack(12.5, LAYOUT, [0.25, 0.5, 1.0], results, sensors, _codes(results))
    sensors[:] = 0.0  # the group's vector is reused by the next tick: the block has its own copy
    assert block.records() == [
        TickRecord(12.5, "c.light", "cbla", [0.1], 0.25, [0.5], 0.02, 3, 5, 0.0125, 0.7, 0.3, False, 1.5, 0.9, False),
        # best action 0.9 lies above the fin's range: as an output level it is clipped to 1
        TickRecord(12.5, "c.fin", "cbla", [0.2, 0.3], 0.5, [0.6, 0.8], None, 3, 5, 0.0125, 1.0, 0.3, True, 1.5, 0.9,
                   True),
        TickRecord(12.5, "c.rule", "prescribed", [0.4], 1.0),
    ]
    r = block.records()[0]
    assert type(r.region) is int and type(r.explored) is bool and type(r.error) is float


def test_best_action_becomes_an_output_level_like_output():
    results = [None, _result([0.5, 0.5], [0.3], 0.1), None]
    block = TickBlock.pack(0.0, LAYOUT, [0.0, 0.0, 0.0], results, np.zeros(4), _codes(results))
    assert math.isclose(block.records()[1].best_action, (0.3 - 0.2) * 2.5)


def test_every_field_taken_from_the_engine_result_lands_in_its_own_place():
    """Each field of the spec that is packed from the engine's result gets a value of its own (0, 1, 2 ...
    as its kind allows), so a row packed in another order than the spec's comes back with swapped values."""
    kinds = {f.name: f.kind for f in FIELDS}
    values = {name: (k % 2 == 1 if kinds[name] is FLAG else k if kinds[name] is INT else k + 0.5)
              for k, name in enumerate(RESULT_FIELDS)}
    result = _result([0.5], [0.7], 0.02)
    for name, value in values.items():
        setattr(result, name, value)
    record = TickBlock.pack(3.0, LAYOUT, [0.25, 0.5, 1.0], [result, None, None], np.zeros(4), _codes([result, None, None])).records()[0]
    assert {name: getattr(record, name) for name in RESULT_FIELDS} == values
    assert (record.time, record.output, record.error, record.best_action) == (3.0, 0.25, 0.02, 0.7)


def test_predictions_of_any_layout_pack_as_their_float64_values():
    """An engine may hand a strided view, an integer array or a list: the block holds the same floats."""
    strided = np.arange(6.0)[::3]  # [0.0, 3.0], not contiguous
    results = [_result([0.5], [0.1], 0.0), _result([0.5, 0.5], [0.3], 0.1), None]
    results[0].prediction = np.array([1], dtype=np.int64)
    results[1].prediction = strided
    block = TickBlock.pack(1.0, LAYOUT, [0.0, 0.0, 0.0], results, np.arange(8.0)[::2], _codes(results))
    light, fin, rule = block.records()
    assert light.prediction == [1.0] and fin.prediction == [0.0, 3.0] and rule.prediction is None
    assert (light.sensors, fin.sensors, rule.sensors) == ([0.0], [2.0, 4.0], [6.0])


def _codes(results):
    """The engine codes of a group whose learners tick as CBLA and the rest as prescribed."""
    return [ENGINE_CODES["prescribed" if r is None else "cbla"] for r in results]
