"""node_support.heap: a warm process's objects leave the collector's passes; its garbage does not survive."""
from __future__ import annotations

import gc
import weakref

import pytest
import rclpy
from rclpy.parameter import Parameter
from tail_control.node_support import bring_down, bring_up, freeze_long_lived
from tail_control.nodes.inner_loop import InnerLoop


class _Cycle:
    def __init__(self):
        self.me = self


@pytest.fixture
def unfrozen():
    gc.unfreeze()
    yield
    gc.unfreeze()


def test_live_objects_leave_the_passes_and_garbage_is_collected_first(unfrozen):
    live = [[i] for i in range(20_000)]           # container objects the collector tracks
    garbage = _Cycle()
    dead = weakref.ref(garbage)
    del garbage                                    # only a pass frees a cycle
    walked_before = len(gc.get_objects())
    frozen = freeze_long_lived()
    assert dead() is None                          # collected, not frozen with the rest
    assert frozen >= len(live)
    walked = gc.get_objects()
    assert len(walked) < 0.01 * walked_before       # a full pass now walks almost nothing
    assert not any(o is live[0] or o is live[-1] for o in walked)
    new = [[0]]                                    # what a loop allocates afterwards is collected as usual
    assert any(o is new[0] for o in gc.get_objects())


def test_a_configured_node_is_frozen(unfrozen):
    rclpy.init()
    try:
        node = InnerLoop(parameter_overrides=[Parameter("tail", value="usrt")])
        assert gc.get_freeze_count() == 0
        bring_up(node)                              # configure compiles the kernels, then freezes
        try:
            assert gc.get_freeze_count() > 10_000
            assert not any(o is node.controller for o in gc.get_objects())
        finally:
            bring_down(node)
            node.destroy_node()
    finally:
        rclpy.try_shutdown()
