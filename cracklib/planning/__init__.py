"""Planning: crack graph -> scan nodes -> least-cost path -> exploration plan.

The robot's time model and the raster baseline too.

Modules
-------
exploration
    The exploration plan: the scans in path order, in world coordinates.
nodes
    Scan nodes: one scan line across each branch of a crack graph, at its midpoint.
raster
    The raster baseline: cover the whole tile with parallel scan lines.
route
    The least-cost visiting order of the scan nodes (the paper's "shortest path").
timing
    The robot's time model: how long moves and scans take.
"""

from __future__ import annotations

from cracklib.planning import exploration, nodes, raster, route, timing
from cracklib.planning.exploration import ExplorationPlan, PlannedScan, plan_exploration
from cracklib.planning.nodes import (
    DEFAULT_OFFSET_PX,
    SCAN_OFFSET_M,
    ScanNode,
    midpoint_normal,
    scan_line,
    scan_nodes,
)
from cracklib.planning.raster import RASTER_PATTERNS, RasterPlan, raster_plan
from cracklib.planning.route import (
    AUTO_EXACT_MAX_N,
    BRUTE_FORCE_MAX_N,
    EXACT_MAX_N,
    PATH_METHODS,
    PathPlan,
    mst_length,
    plan_path,
    time_planners,
)
from cracklib.planning.timing import TimeModel

__all__ = [
    "PlannedScan",
    "ExplorationPlan",
    "plan_exploration",
    "DEFAULT_OFFSET_PX",
    "SCAN_OFFSET_M",
    "ScanNode",
    "scan_nodes",
    "midpoint_normal",
    "scan_line",
    "RASTER_PATTERNS",
    "RasterPlan",
    "raster_plan",
    "EXACT_MAX_N",
    "AUTO_EXACT_MAX_N",
    "BRUTE_FORCE_MAX_N",
    "PATH_METHODS",
    "PathPlan",
    "plan_path",
    "time_planners",
    "mst_length",
    "TimeModel",
    "exploration",
    "nodes",
    "raster",
    "route",
    "timing",
]
