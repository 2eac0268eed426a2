"""The online loop: camera -> detect -> analyse -> plan -> scan -> classify.

The paper's complete algorithm for one scene. Every stage's output is kept in
the :class:`SceneResult`, so a reader can see where a false positive or a
miss came from.

The rig
-------
The loop drives any object with these members (the emulator's is
:class:`emulator.rig.EmulatedRig`; a real rig needs the same five):

``render() -> (H, W, 3) uint8``
    The camera image.
``pixel_to_world(px (N, 2)) -> (N, 3)``
    Image points to world points on the work surface, m.
``px_per_m``
    Camera pixels per metre on the work surface.
``clock_s``
    The robot's clock, s.
``execute(plan, *, meta) -> run``
    Run a :class:`cracklib.planning.ExplorationPlan`; ``run.recordings``
    (one Recording per completed scan, ``meta['node_id']``), ``run.failures``
    (``{'node_id', 'reason'}`` for skipped scans) and ``run.robot_time_s``.

The detector is any object with ``detect(image) -> (boxes_px (K, 4), scores
(K,))`` and the classifier any callable ``classify(recordings) -> (N,)``
probabilities of a crack.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cracklib.check import check_option, check_positive

__all__ = ["CrackResult", "SceneResult", "explore_scene"]


@dataclass(frozen=True, eq=False)
class CrackResult:
    """One detection followed through the loop.

    Attributes
    ----------
    box_px : (4,) ndarray of float
        The detection (x0, y0, x1, y1), image pixels.
    score : float
        Detector score.
    offset_px : (2,) ndarray of int
        The crop's top-left corner in the image.
    graph : CrackGraph
        The crop's skeleton graph (crop pixels).
    nodes : list of ScanNode
        Scan nodes, in crop pixels (add ``offset_px`` for image pixels).
    plan : ExplorationPlan or None
        Its exploration plan (None when there is nothing to scan).
    recordings : tuple of Recording
        One per completed scan.
    failures : tuple of dict
        Skipped scans with their reasons.
    proba : (S,) ndarray of float
        P(crack) per completed scan.
    is_crack : (S,) ndarray of bool
        ``proba >= threshold``.
    robot_time_s : float
        Robot time of this crack's exploration, s.
    note : str
        Why nothing was scanned, when nothing was ("empty graph", ...).
    """

    box_px: np.ndarray
    score: float
    offset_px: np.ndarray
    graph: object
    nodes: list
    plan: object
    recordings: tuple = ()
    failures: tuple = ()
    proba: np.ndarray = field(default_factory=lambda: np.zeros(0))
    is_crack: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    robot_time_s: float = 0.0
    note: str = ""

    @property
    def confirmed(self) -> bool:
        """Touch confirmed at least one node as crack."""
        return bool(np.any(self.is_crack))

    @property
    def n_branches(self) -> int:
        """The paper's branch count: +1 for each scanned segment classified as crack."""
        return int(np.sum(self.is_crack))


@dataclass(frozen=True, eq=False)
class SceneResult:
    """A whole scene: the image, the detections and each crack's result.

    Attributes
    ----------
    image : (H, W, 3) ndarray of uint8
        The camera image.
    boxes_px : (K, 4) ndarray of float
        The detections explored: above the score threshold, not nested in a
        higher-scoring one (:func:`cracklib.vision.suppress_nested`).
    scores : (K,) ndarray of float
        Their scores.
    cracks : tuple of CrackResult
        One per detection.
    robot_time_s : float
        Total robot time of the scene, s.
    """

    image: np.ndarray
    boxes_px: np.ndarray
    scores: np.ndarray
    cracks: tuple
    robot_time_s: float

    @property
    def n_nodes(self) -> int:
        """Scans completed over all cracks."""
        return sum(len(c.recordings) for c in self.cracks)

    @property
    def found_nothing(self) -> bool:
        """No detection, or no detection with anything to scan."""
        return self.n_nodes == 0


def explore_scene(
    rig,
    *,
    detector,
    classify,
    threshold: float = 0.5,
    vision_method: str = "paper",
    offset_m: float = 0.015,
    margin_px: int = 10,
    score_threshold: float = 0.5,
    time_model=None,
    meta: dict | None = None,
) -> SceneResult:
    """Run the paper's complete algorithm on one scene.

    Parameters
    ----------
    rig : object
        The robot, camera and finger (see the module docstring).
    detector : object
        ``detect(image) -> (boxes_px, scores)``.
    classify : callable
        ``classify(recordings) -> (N,) P(crack)``.
    threshold : float
        Decision threshold on P(crack) (0.5, or a recall-first operating point).
    vision_method : {'paper', 'robust'}
        Front end of :func:`cracklib.vision.analyse` on each crop.
    offset_m : float
        Shift of the scan's left / right points from the branch midpoint, m.
    margin_px : int
        Margin added around each detection before cropping, px.
    score_threshold : float
        Detections below this score are ignored.
    time_model : cracklib.planning.TimeModel, optional
        Robot time model of the plans.
    meta : dict, optional
        Metadata added to every recording (e.g. the scene id).

    Returns
    -------
    SceneResult
        A scene with no detection (or none with a branch) is a result with zero
        scans, not an error; a detection whose crop gives an empty graph is kept
        with ``note='empty graph'``; an unreachable scan is skipped, its reason
        recorded, and the rest of the exploration goes on.
    """
    from cracklib import planning, vision
    from cracklib.vision.detector import crops, suppress_nested

    check_option("vision_method", vision_method, vision.METHODS)
    check_positive("offset_m", offset_m)
    if not 0.0 <= float(threshold) <= 1.0:
        raise ValueError(f"'threshold' must lie in [0, 1], got {threshold!r}.")
    t0 = rig.clock_s
    image = rig.render()
    boxes, scores = detector.detect(image)
    boxes = np.asarray(boxes, float).reshape(-1, 4)
    scores = np.asarray(scores, float).reshape(-1)
    keep = scores >= score_threshold
    boxes, scores = boxes[keep], scores[keep]
    keep = suppress_nested(boxes, scores)
    boxes, scores = boxes[keep], scores[keep]
    parts, offsets = crops(image, boxes, margin_px=margin_px)
    cracks = []
    for k, (box, score) in enumerate(zip(boxes, scores, strict=True)):
        crop, offset = parts[k], offsets[k]
        graph = vision.analyse(crop, method=vision_method)
        if graph.is_empty:
            cracks.append(
                CrackResult(box, float(score), offset, graph, [], None, note="empty graph")
            )
            continue
        nodes = planning.scan_nodes(graph, offset_m=offset_m, px_per_m=rig.px_per_m)

        def to_world(px, offset=offset):
            return rig.pixel_to_world(np.asarray(px, float) + offset)

        try:
            plan = planning.plan_exploration(nodes, to_world=to_world, time_model=time_model)
        except ValueError as exc:  # e.g. two branches with the same midpoint
            cracks.append(CrackResult(box, float(score), offset, graph, nodes, None,
                                      note=f"no plan: {exc}"))  # fmt: skip
            continue
        run = rig.execute(plan, meta={"detection": k, **(meta or {})})
        proba = np.asarray(classify(list(run.recordings)), float).reshape(-1)
        if len(proba) != len(run.recordings):
            raise ValueError(
                f"'classify' returned {len(proba)} probabilities for {len(run.recordings)} "
                "recordings."
            )
        cracks.append(
            CrackResult(
                box, float(score), offset, graph, nodes, plan,
                recordings=run.recordings, failures=run.failures, proba=proba,
                is_crack=proba >= threshold, robot_time_s=run.robot_time_s,
                note="" if run.recordings else "every scan failed",
            )
        )  # fmt: skip
    return SceneResult(image, boxes, scores, tuple(cracks), rig.clock_s - t0)
