"""The compiler's rule data runs as written: a small .sculpt file compiled, its engines and drivers driven."""

import numpy as np
import pytest

from sculptor.drivers import LedDriverBank, SmaControllerBank
from sculptor.lang import compile_source
from sculptor.prescribed import ClusterActivityNode, PrescribedEngine

SOURCE = """
sculpture "rules"

cluster c1 {
    board teensy { serial = "1"  protocol = 1 }
    ir_proximity ir_f { pin = "A0" }
    ir_proximity ir_s { pin = "A1" }
    sma_wire sma { pin = "pwm0" }
    sma_controller sma_ctl { drives = sma }
    vibration_motor motor { pin = "pwm1" }
    led_driver motor_drv { drives = motor  rate = 0.1 }
    high_power_led led { pin = "pwm2" }
    led_driver led_drv { drives = led  rate = 0.05 }

    node fin : half_fin {
        output = sma_ctl
        inputs = [ir_f]
        prescribed {
            when ir_f > 1000 until ir_f < 800 { set 100 % }
            random(every = 1 s) { set 100 %, hold 1.5 s }
        }
    }
    node reflex : reflex {
        output = motor_drv
        inputs = [ir_s]
        prescribed {
            when ir_s > 1000 until ir_s < 800 { pulse 100 %, on 1 s, off 1 s }
            otherwise { off }
        }
    }
    node light : light {
        output = led_drv
        inputs = [ir_f]
        prescribed {
            when ir_f > 1000 until ir_f < 800 { set 100 %, hold 3 s }
            otherwise { ramp 0, rate 0.5 }
            random(every = 1 s, probability = cluster, neighbours = [reflex], neighbour_probability = 5 %) { set 100 %, hold 3 s }
        }
    }
    activity act { counts = [led, sma]  active_above = 50 %  peak = 0.5  mean = 1  sigma = 0.9  clamp = 0..0.5 }
}
"""


@pytest.fixture(scope="module")
def graph():
    result = compile_source(SOURCE, "rules.sculpt")
    assert result.graph is not None, [d.message for d in result.diagnostics]
    return result.graph


def engine_for(graph, name: str, seed: int = 1) -> PrescribedEngine:
    node = graph.node(name)
    cluster = next(c for c in graph.clusters if c.name == node.cluster)
    return PrescribedEngine(node.prescribed, seed, activity=cluster.activity, name=node.name)


def test_compiled_light_responds_holds_and_ramps_down(graph):
    light = engine_for(graph, "c1.light")
    inputs = {"c1.ir_f": 0.0, "node:c1.act": 0.0, "node:c1.reflex": 0.0}
    assert set(light.inputs) == set(inputs)
    assert light.tick(0.0, inputs) == 0.0
    assert light.tick(1.0, {**inputs, "c1.ir_f": 2000.0}) == 1.0  # within one period
    levels = [light.tick(t, inputs) for t in (2.0, 3.0, 4.0, 5.0, 6.0)]
    assert levels == [1.0, 1.0, 0.5, 0.0, 0.0]  # held to 3 s after 1 s, then ramps down at 0.5 per s


def test_compiled_reflex_pulses(graph):
    reflex = engine_for(graph, "c1.reflex")
    assert [reflex.tick(0.5 * i, {"c1.ir_s": 1500.0}) for i in range(8)] == [1.0, 1.0, 0.0, 0.0] * 2


def test_compiled_random_activation_uses_the_cluster_probability(graph):
    fin = engine_for(graph, "c1.fin", seed=4)
    activity = ClusterActivityNode(graph.activities[0])
    p = activity.update({"c1.led": 1.0, "c1.sma": 0.0})  # n = 1 = mean: the peak
    assert p == 0.5
    on = [fin.tick(float(t), {"c1.ir_f": 0.0, "node:c1.act": p}) for t in range(4000)]
    # 1.5 s activations checked every 1 s: an activation spans 2 ticks, so the on-fraction
    # is 2p / (1 + p) = 2/3 at p = 0.5; tolerance 0.03 (about 4 standard deviations).
    assert np.mean(on) == pytest.approx(2 * 0.5 / 1.5, abs=0.03)


def test_compiled_drivers_build_banks(graph):
    leds = [d for d in graph.drivers if d.kind == "led_driver"]
    smas = [d for d in graph.drivers if d.kind == "sma_controller"]
    wire = graph.device(next(c.device for c in graph.channels if c.name == smas[0].channel))
    led_bank = LedDriverBank.from_params([d.params for d in leds])
    sma_bank = SmaControllerBank.from_params([d.params for d in smas], [wire.sma])
    assert sorted(led_bank.rates) == [0.05, 0.1]
    assert sma_bank.max_level[0] <= wire.sma.max_level
    for _ in range(200):
        sma_bank.step([1.0], 0.05)
    assert 0.95 <= sma_bank.temperatures[0] <= 1.0
