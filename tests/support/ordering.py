"""The order the suite runs in: modules that hold slow tests first."""

from __future__ import annotations


def slow_modules_first(items: list) -> list:
    """The modules holding slow tests first, each module's tests kept together and in order (so a module fixture
    is built once): xdist workers then take the long tests early and end together instead of one waiting on the
    other's last long test. The same order in every worker, as xdist requires."""
    modules: dict[str, list] = {}
    for item in items:
        modules.setdefault(item.nodeid.split("::")[0], []).append(item)
    order = sorted(modules.values(), key=lambda group: not any(i.get_closest_marker("slow") for i in group))
    return [item for group in order for item in group]
