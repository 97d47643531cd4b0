"""The suite's order (support.ordering): modules holding a slow test first, each module's tests together and in
their order, the rest as collected."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from support.ordering import slow_modules_first


def _item(nodeid: str, slow: bool = False):
    return SimpleNamespace(nodeid=nodeid, get_closest_marker=lambda name: object() if slow and name == "slow" else None)


def test_modules_with_slow_tests_go_first_and_stay_whole():
    items = [_item("a.py::t1"), _item("b.py::t1"), _item("b.py::t2", slow=True), _item("c.py::t1"),
             _item("d.py::t1", slow=True), _item("a.py::t2")]
    got = [i.nodeid for i in slow_modules_first(items)]
    assert got == ["b.py::t1", "b.py::t2", "d.py::t1", "a.py::t1", "a.py::t2", "c.py::t1"]


@pytest.mark.window
def test_a_window_marked_test_is_marked_slow(request):
    """conftest marks every `window` test slow, so `-m "not slow"` leaves the real window out."""
    assert request.node.get_closest_marker("slow") is not None
