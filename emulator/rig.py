"""The emulated rig: what the online loop sees of the robot, camera and finger.

:class:`EmulatedRig` implements the interface :mod:`cracklib.pipeline.online` documents
(``render``, ``pixel_to_world``, ``px_per_m``, ``clock_s``, ``execute``), so
the loop runs on the emulator here and on a real rig with the same five
members. Ground truth stays on this side: :meth:`EmulatedRig.truth` scores a
finished scan from the tile's geometry, after the fact.

The emulator does not run the loop: :func:`open_rig` makes a rig for a
surface, the pipeline (:func:`cracklib.pipeline.datasets.explore_surface`) runs
:func:`cracklib.pipeline.online.explore_scene` on it, and :func:`label_scans` labels
the scans from the geometry. :func:`modality_runs` lists the surfaces of the
paper's three online modalities.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field

import numpy as np

from cracklib.check import check_int, check_rng

__all__ = [
    "MODALITIES",
    "EmulatedRig",
    "RigRun",
    "label_scans",
    "match_to_truth",
    "modality_runs",
    "open_rig",
    "plain_render_truth",
    "scan_truth",
]

MODALITIES = ("1 single and multiple", "2 occluded", "3 painted")


@dataclass(frozen=True, eq=False)
class RigRun:
    """What executing a plan produced.

    Attributes
    ----------
    recordings : tuple of Recording
        One per completed scan, ``meta['node_id']`` = the node's index.
    failures : tuple of dict
        Scans skipped, each ``{'node_id', 'reason'}`` (e.g. unreachable).
    robot_time_s : float
        Simulated robot time of the run, s (travel included).
    """

    recordings: tuple
    failures: tuple = field(default_factory=tuple)
    robot_time_s: float = 0.0


def _segment_polyline_distance(a, b, pts, n=64) -> float:
    """Smallest distance between segment a-b and a polyline (sampled along a-b)."""
    s = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    best = np.inf
    for p, q in zip(pts[:-1], pts[1:], strict=True):
        d = q - p
        len2 = float(d @ d)
        t = np.zeros(len(s)) if len2 == 0 else np.clip(((s - p) @ d) / len2, 0.0, 1.0)
        best = min(best, float(np.min(np.hypot(*(s - (p + t[:, None] * d)).T))))
    return best


def scan_truth(surface, start_uv_m, end_uv_m) -> dict:
    """Ground truth of a scan from the tile's geometry (never seen by the sensor).

    The label comes from what the scan's line crosses on the surface's true
    graph (:attr:`emulator.surfaces.Surface.truth`): ``crack`` when it crosses
    a groove (covered or not), ``no_crack`` otherwise, also on a board whose
    other strokes are grooves. The branch of the truth is the one crossed
    nearest the planned crossing point (the scan's middle: scans are centred
    on their node); its width is the width of the crossed segment.

    Parameters
    ----------
    surface : emulator.surfaces.Surface
        The tile.
    start_uv_m, end_uv_m : (2,) array_like of float
        The scan's ends in the tile frame, m.

    Returns
    -------
    dict
        ``label``; ``branch`` (index of the true graph's edge: the groove
        crossed nearest the scan's middle, else the nearest edge, or None);
        ``crack`` (its connected component), ``kind``, ``width_m`` (at the
        crossing; the edge's widest segment when not crossed), ``length_m``
        (its extent as a groove, :meth:`~emulator.truth.TruthGraph.extent_m`)
        and ``orientation_rad`` of that edge (end minus start, folded into
        [0, pi)), ``distance_m`` from the path to its centre line,
        ``crossing_offset_m`` (where along the scan it is crossed, from the
        middle), ``crossing_angle_rad`` (between the scan and the edge's
        normal there), ``n_grooves_crossed`` and ``painted`` (the path crosses
        paint and no groove).

    Examples
    --------
    >>> from emulator.surfaces import CrackBranchGeometry, crack_surface
    >>> b = CrackBranchGeometry(np.array([[0.03, 0.0], [0.03, 0.06]]), 0.004)
    >>> s = crack_surface((b,), surface_id="t", tile_size_m=0.06, px_per_m=1000, rng=0)
    >>> scan_truth(s, [0.02, 0.03], [0.04, 0.03])["label"]
    'crack'
    >>> scan_truth(s, [0.005, 0.01], [0.01, 0.01])["label"]
    'no_crack'
    """
    from emulator.truth import scan_crossings

    a, b = np.asarray(start_uv_m, float), np.asarray(end_uv_m, float)
    out = {"label": "no_crack", "branch": None, "crack": None, "kind": None, "width_m": None,
           "length_m": None, "orientation_rad": None, "distance_m": None,
           "crossing_offset_m": None, "crossing_angle_rad": None, "n_grooves_crossed": 0,
           "painted": False}  # fmt: skip
    graph = surface.truth
    if not graph.edges:
        return out
    crossings = scan_crossings(graph, a, b)
    middle = float(np.hypot(*(b - a))) / 2
    grooves = [c for c in crossings if c["kind"] in ("groove", "covered")]
    picked = min(grooves or crossings, key=lambda c: abs(c["s_m"] - middle), default=None)
    if picked is not None:
        k = picked["edge"]
    else:
        dists = [_segment_polyline_distance(a, b, e.points_m) for e in graph.edges]
        k = int(np.argmin(dists))
    edge = graph.edges[k]
    out.update(
        branch=k,
        crack=int(edge.crack),
        kind=edge.kind,
        width_m=float(picked["width_m"] if picked else np.max(edge.widths_m)),
        length_m=graph.extent_m(k),
        orientation_rad=edge.orientation_rad,
        distance_m=_segment_polyline_distance(a, b, edge.points_m),
        n_grooves_crossed=len(grooves),
        painted=bool(crossings) and not grooves,
    )
    if picked is not None:
        out.update(crossing_offset_m=float(picked["s_m"] - middle),
                   crossing_angle_rad=float(picked["angle_rad"]))  # fmt: skip
    if grooves:
        out["label"] = "crack"
    return out


class EmulatedRig:
    """The emulator behind the online loop's interface.

    Parameters
    ----------
    world : emulator.world.World
        The scene (tile, robot, camera).
    sensor : emulator.finger.FingerSensor
        The mounted finger.
    rng : None, int or numpy.random.Generator
        Random source of the sensor's noise: one draw, the root of every
        scan's own stream (:class:`emulator.acquire.ScanNoise`), so a scan's
        noise depends on where it goes, not on the scans made before it.

    Examples
    --------
    >>> from emulator.finger import FingerSensor, load_params
    >>> from emulator.tiles import build_tile
    >>> from emulator.world import World
    >>> params, setups = load_params()
    >>> with World(build_tile("rig-crack-5mm", px_per_m=1000)) as world:
    ...     rig = EmulatedRig(world, FingerSensor(params, setups["panda"], rng=0), rng=0)
    ...     centre = rig.pixel_to_world([[319.5, 239.5]])[0]
    >>> np.round(centre, 3).tolist()  # the camera looks at the tile's centre
    [0.5, 0.0, 0.005]
    """

    def __init__(self, world, sensor, *, rng=None):
        self.world = world
        self.sensor = sensor
        from emulator.acquire import ScanNoise

        self.noise = ScanNoise(rng)

    def render(self) -> np.ndarray:
        """The camera image, (H, W, 3) uint8 RGB."""
        return self.world.render()

    @property
    def px_per_m(self) -> float:
        """Camera pixels per metre on the work surface."""
        return float(self.world.camera.px_per_m)

    @property
    def clock_s(self) -> float:
        """The robot's simulated clock, s."""
        return float(self.world.clock_s)

    def pixel_to_world(self, px) -> np.ndarray:
        """Image points (N, 2) (x, y) px -> world points (N, 3) m on the tile's top face."""
        return self.world.camera.pixel_to_world(px, z_m=self.world.tile_pose.top_z_m)

    def execute(self, plan, *, meta=None) -> RigRun:
        """Run an exploration plan; a scan the robot cannot reach is skipped, with its reason.

        Parameters
        ----------
        plan : cracklib.planning.ExplorationPlan
            In world coordinates (through :meth:`pixel_to_world`).
        meta : dict, optional
            Metadata added to every recording.

        Returns
        -------
        RigRun
        """
        from emulator.acquire import execute_plan

        recs, failures, _, seconds = execute_plan(
            self.world, self.sensor, plan, rng=self.noise, meta=meta, unreachable="skip"
        )
        return RigRun(recs, failures, seconds)

    def truth(self, recording) -> dict:
        """Ground truth of a finished scan, from the tile's geometry."""
        start, end = recording.meta["scan_start_m"], recording.meta["scan_end_m"]
        uv = self.world.tile_pose.world_to_tile(np.array([start, end]))
        return scan_truth(self.world.surface, uv[0], uv[1])


@contextlib.contextmanager
def open_rig(surface, tile_pose, *, rng=None, noise_scale: float = 1.0):
    """An :class:`EmulatedRig` on a fresh World with a newly mounted panda finger.

    The pipeline runs its loop on it (:func:`cracklib.pipeline.datasets.explore_surface`
    passes it to :func:`cracklib.pipeline.online.explore_scene`), then labels the scans
    with :func:`label_scans`; the World closes when the block ends.

    Parameters
    ----------
    surface : emulator.surfaces.Surface
        The tile or board.
    tile_pose : emulator.surfaces.TilePose
        Where it lies.
    rng : None, int or numpy.random.Generator
        Random source of the mounting, then of the root of the scans' own
        noise streams (:class:`emulator.acquire.ScanNoise`).
    noise_scale : float
        Scale of the finger's white noise (see :func:`emulator.acquire.make_dataset`).

    Yields
    ------
    EmulatedRig

    Examples
    --------
    >>> from emulator.tiles import build_tile
    >>> from emulator.surfaces import TilePose
    >>> s = build_tile("rig-crack-5mm", px_per_m=1000)
    >>> pose = TilePose(centre_m=(0.5, 0.0), yaw_rad=0.0, top_z_m=s.thickness_m, size_m=s.size_m)
    >>> with open_rig(s, pose, rng=0) as rig:
    ...     rig.render().shape[2]
    3
    """
    from emulator.acquire import _setups
    from emulator.finger import FingerSensor
    from emulator.world import World

    rng = check_rng(rng)
    params, setups = _setups(float(noise_scale))
    with World(surface, tile_pose=tile_pose) as world:
        yield EmulatedRig(world, FingerSensor(params, setups["panda"], rng=rng), rng=rng)


def label_scans(rig, result, *, meta=None, paper_truth=None) -> list:
    """The scans of an online run on ``rig``, labelled from the geometry.

    Each recording gets, in its metadata, its ground truth (:func:`scan_truth`:
    ``label`` from what the scan's line crosses), the one-to-one match of its
    vision branch to the true graph (``matched``, :func:`match_to_truth`), the
    detection's true crack (``detection_truth``) and what vision measured of
    the branch it scanned (``measured``: the branch's length and orientation
    in the tile frame, from its pixels projected through the camera, and the
    scan's angle to the branch's local normal).

    Parameters
    ----------
    rig : EmulatedRig
        The rig the run used (still open: :func:`open_rig`).
    result : cracklib.pipeline.online.SceneResult
        What the loop returned.
    meta : dict, optional
        The run's metadata (its ``exploration`` names the acquisitions).
    paper_truth : list of dict, optional
        :func:`plain_render_truth` of the surface: adds ``truth_paper`` (the
        paper's protocol) to every recording.

    Returns
    -------
    list of Recording
        Every completed scan, labelled.
    """
    from cracklib.tactile.geometry import orientation_rad, polyline_length
    from cracklib.types import Recording
    from cracklib.vision import branch_polyline

    surface, tile_pose = rig.world.surface, rig.world.tile_pose
    labelled = []
    for k, crack in enumerate(result.cracks):
        if not crack.recordings:
            continue

        def to_tile(px, offset=crack.offset_px):
            return tile_pose.world_to_tile(rig.pixel_to_world(px + offset))

        # The skeleton chain covers the crack (matching, tangents); its simplified
        # polyline is what a branch's length is measured over (as Branch.length_px).
        uvs = [to_tile(b.points_px) for b in crack.graph.branches]
        lengths = [polyline_length(to_tile(branch_polyline(b))) for b in crack.graph.branches]
        matched, detection = match_to_truth(uvs, surface.truth, lengths_m=lengths)
        for rec, p in zip(crack.recordings, crack.proba, strict=True):
            node = int(rec.meta["node_id"])
            uv = uvs[node]
            truth = rig.truth(rec)
            info = {
                **rec.meta,
                "acquisition_id": f"{(meta or {}).get('exploration', 'x')}-d{k}-n{node}",
                "label": truth["label"],
                "truth": truth,
                "matched": matched[node],
                "detection_truth": detection,
                "tile_pose": {"centre_m": [float(c) for c in tile_pose.centre_m],
                              "yaw_rad": float(tile_pose.yaw_rad)},
                "measured": {"length_m": lengths[node],
                             "orientation_rad": orientation_rad(uv[0], uv[-1]),
                             "crossing_angle_rad": _crossing_angle(uv, rec, tile_pose),
                             "online_proba": float(p)},
            }  # fmt: skip
            if paper_truth is not None:
                info["truth_paper"] = _paper_node_truth(uv, paper_truth)
            labelled.append(Recording(rec.t_s, rec.channels, info, rec.pose_m))
    return labelled


#: Distance within which a vision branch's centre line covers a true one, m
#: (skeleton and camera projection errors; half the widest groove).
MATCH_TOL_M = 3e-3
#: Half-length of the vision branch around its midpoint whose direction is the
#: crack's local tangent at the crossing point, m.
TANGENT_HALF_LENGTH_M = 4e-3


def match_to_truth(measured_uv, graph, *, tol_m: float = MATCH_TOL_M, lengths_m=None):
    """One detection's vision branches matched one-to-one to the surface's true graph.

    Parameters
    ----------
    measured_uv : list of (N, 2) ndarray
        The detection's branches in the tile frame, m (its graph's order).
    graph : emulator.truth.TruthGraph
        The surface's true graph.
    tol_m : float
        Coverage distance of :func:`cracklib.tactile.match_branches`, m.
    lengths_m : sequence of float, optional
        The measured length of each vision branch, m (e.g. over its simplified
        polyline, :func:`cracklib.vision.branch_polyline`); default the
        polyline length of ``measured_uv``.

    Returns
    -------
    matched : list of dict
        Per vision branch: ``branch`` (its one-to-one true edge, or None),
        ``topology`` ('one-to-one', 'split', 'merge', 'split+merge' or
        'unmatched'), ``length_m`` (its extent as a groove,
        :meth:`emulator.truth.TruthGraph.extent_m`) and ``orientation_rad`` of the true edge,
        and the summed true and measured lengths of its group
        (``group_true_length_m``, ``group_measured_length_m``: the matched
        geometry a split or merge is compared over).
    detection : dict
        ``crack`` (the true crack the detection covers most, or None),
        ``n_branches`` (that crack's groove edges), ``n_branches_drawn``
        (all its edges, paint included), ``n_topology_errors`` of the match.
    """
    from cracklib.metrics import match_branches
    from cracklib.tactile.geometry import polyline_length

    edges = graph.edges
    m = match_branches(list(measured_uv), [e.points_m for e in edges], tol_m=tol_m)
    partner = dict(m.pairs)
    if lengths_m is None:
        lengths = np.array([polyline_length(u) for u in measured_uv])
    else:
        lengths = np.asarray(lengths_m, float).reshape(-1)
        if len(lengths) != len(measured_uv):
            raise ValueError(f"'lengths_m' must hold one length per branch ({len(measured_uv)}), "
                             f"got {len(lengths)}.")  # fmt: skip
    matched = []
    group_of = {}
    for gm, gt in m.groups():
        for i in gm:
            group_of[i] = (gm, gt)
    for i in range(len(measured_uv)):
        j = partner.get(i)
        gm, gt = group_of.get(i, ((i,), () if j is None else (j,)))
        if not gt:
            topology = "unmatched"
        elif len(gm) == 1 and len(gt) == 1:
            topology = "one-to-one"
        elif len(gt) == 1:
            topology = "split"
        elif len(gm) == 1:
            topology = "merge"
        else:
            topology = "split+merge"
        e = None if j is None else edges[j]
        matched.append({
            "branch": j, "topology": topology,
            "kind": None if e is None else e.kind,
            "length_m": None if e is None else graph.extent_m(j),
            "orientation_rad": None if e is None else e.orientation_rad,
            "group_true_length_m": float(sum(graph.extent_m(t) for t in gt)) if gt else None,
            "group_measured_length_m": float(lengths[list(gm)].sum()),
        })  # fmt: skip
    detection = {"crack": None, "n_branches": 0, "n_branches_drawn": 0,
                 "n_topology_errors": int(m.n_topology_errors)}  # fmt: skip
    if edges and len(measured_uv):
        cover = (m.coverage * lengths[:, None]).sum(axis=0)
        by_crack = {}
        for j, e in enumerate(edges):
            by_crack[e.crack] = by_crack.get(e.crack, 0.0) + float(cover[j])
        best = max(by_crack, key=by_crack.get)
        if by_crack[best] > 0:
            drawn = graph.n_branches(best, grooves_only=False)
            detection.update(crack=int(best), n_branches=graph.n_branches(best),
                             n_branches_drawn=drawn)  # fmt: skip
    return matched, detection


def _crossing_angle(uv, recording, tile_pose) -> float:
    """Angle between a scan and the vision branch's normal near the scan's middle, rad.

    The branch's local direction is its chord over the points within
    :data:`TANGENT_HALF_LENGTH_M` (arc length) of the point nearest the scan's
    middle; 0 when the scan runs along that normal.
    """
    ends = tile_pose.world_to_tile(
        np.array([recording.meta["scan_start_m"], recording.meta["scan_end_m"]])
    )
    direction = ends[1] - ends[0]
    direction = direction / max(float(np.hypot(*direction)), 1e-12)
    centre = ends.mean(axis=0)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(uv, axis=0).T))])
    i = int(np.argmin(np.hypot(*(uv - centre).T)))
    near = np.abs(arc - arc[i]) <= TANGENT_HALF_LENGTH_M
    pts = uv[near] if near.sum() >= 2 else uv
    tangent = pts[-1] - pts[0]
    tangent = tangent / max(float(np.hypot(*tangent)), 1e-12)
    return float(np.arcsin(min(1.0, abs(float(direction @ tangent)))))


def _paper_node_truth(uv, ground) -> dict:
    """The paper's truth of a node: the plain render's branch nearest its midpoint.

    ``ground`` is :func:`plain_render_truth`'s list (tile frame, so the known
    rotation is already undone).
    """
    from cracklib.tactile.geometry import orientation_rad, polyline_length

    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(uv, axis=0).T))])
    mid = np.array([np.interp(arc[-1] / 2, arc, uv[:, 0]), np.interp(arc[-1] / 2, arc, uv[:, 1])])
    if not ground:
        return {"branch": None, "n_branches": 0}
    d = [float(np.hypot(*(g["midpoint_m"] - mid))) for g in ground]
    j = int(np.argmin(d))
    g = ground[j]
    return {"branch": j, "n_branches": len(ground), "distance_m": d[j],
            "length_m": g.get("length_m", polyline_length(g["points_m"])),
            "orientation_rad": orientation_rad(g["points_m"][0], g["points_m"][-1]),
            "width_m": g["width_m"]}  # fmt: skip


def plain_render_truth(surface, *, detector, vision_method: str = "paper") -> list:
    """The paper's ground truth: the same vision pipeline on a plain, unrotated render.

    The surface is shown unoccluded (a covered groove as a plain groove),
    unrotated at the camera's centre, in the default light; the detector and
    :func:`cracklib.vision.analyse` run on it as in the online loop, and each
    branch found is mapped to the tile frame, where the online nodes are too
    (so remapping by the known rotation is exact).

    Returns
    -------
    list of dict
        Per branch: ``points_m`` (tile frame), ``midpoint_m``, ``length_m``
        (over the simplified polyline, as the online nodes), ``width_m`` (the
        mask's median width through the camera's scale).
    """
    from cracklib import vision
    from cracklib.tactile.geometry import polyline_length
    from cracklib.vision.detector import crops, suppress_nested
    from emulator.surfaces import TilePose, crack_surface
    from emulator.world import World

    plain = surface
    if surface.kind in ("occluded_screws", "occluded_textile"):
        plain = crack_surface(
            tuple(surface.cracks), surface_id=f"{surface.surface_id}-plain", kind="crack",
            depth_m=surface.depth_m, tile_size_m=surface.size_m, px_per_m=surface.px_per_m,
            rng=0,
        )  # fmt: skip
    pose = TilePose(centre_m=(0.5, 0.0), yaw_rad=0.0, top_z_m=surface.thickness_m,
                    size_m=surface.size_m)  # fmt: skip
    out = []
    with World(plain, tile_pose=pose, with_robot=False) as world:
        image = world.render()
        boxes, scores = detector.detect(image)
        boxes = np.asarray(boxes, float).reshape(-1, 4)
        scores = np.asarray(scores, float).reshape(-1)
        boxes, scores = boxes[scores >= 0.5], scores[scores >= 0.5]
        boxes = boxes[suppress_nested(boxes, scores)]
        px_per_m = float(world.camera.px_per_m)
        for crop, offset in zip(*crops(image, boxes, margin_px=10), strict=True):
            graph = vision.analyse(crop, method=vision_method)
            for b in graph.branches:
                uv = pose.world_to_tile(
                    world.camera.pixel_to_world(b.points_px + offset, z_m=pose.top_z_m)
                )
                poly = pose.world_to_tile(world.camera.pixel_to_world(
                    vision.branch_polyline(b) + offset, z_m=pose.top_z_m))  # fmt: skip
                mid = pose.world_to_tile(
                    world.camera.pixel_to_world((b.midpoint_px + offset)[None], z_m=pose.top_z_m)
                )[0]
                out.append({"points_m": uv, "midpoint_m": mid, "length_m": polyline_length(poly),
                            "width_m": float(b.width_px) / px_per_m})  # fmt: skip
    return out


def modality_runs(*, n_orientations: int, n_multi: int, n_occluded: int, n_painted: int, rng):
    """The paper's three online modalities as a list of surfaces to explore.

    Modality 1: every crack tile at ``n_orientations`` evenly spread yaws (a
    little jitter in yaw and place) and ``n_multi`` random boards of several
    cracks; modality 2: ``n_occluded`` explorations of the occluded tiles;
    modality 3: ``n_painted`` of the painted (groove-less) tiles.

    Parameters
    ----------
    n_orientations, n_multi, n_occluded, n_painted : int
        Counts (>= 0).
    rng : int or numpy.random.Generator
        Random source of the placements and boards.

    Returns
    -------
    list of (modality, tile_id, Surface, TilePose)
    """
    from emulator import scenes
    from emulator.surfaces import TilePose
    from emulator.tiles import build_tile, tile_definition, tile_ids

    for name, n in (("n_orientations", n_orientations), ("n_multi", n_multi),
                    ("n_occluded", n_occluded), ("n_painted", n_painted)):  # fmt: skip
        check_int(name, n, low=0)
    rng = check_rng(rng)

    def tile_runs(ids, n, modality):
        runs = []
        for k in range(n):
            tile_id = ids[k % len(ids)]
            s = build_tile(tile_id)
            turn = (k // len(ids)) / max(1, -(-n // len(ids)))
            yaw = 2 * np.pi * turn + rng.uniform(-0.2, 0.2)
            p = TilePose(centre_m=(0.5 + rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02)),
                         yaw_rad=yaw, top_z_m=s.thickness_m, size_m=s.size_m)  # fmt: skip
            runs.append((modality, tile_id, s, p))
        return runs

    kinds = {t: tile_definition(t)["kind"] for t in tile_ids("panda")}
    crack_ids = [t for t, k in kinds.items() if k == "crack"]
    occluded_ids = [t for t, k in kinds.items() if k.startswith("occluded")]
    painted_ids = [t for t, k in kinds.items() if k == "painted"]
    runs = tile_runs(crack_ids, n_orientations * len(crack_ids), MODALITIES[0])
    for k in range(n_multi):
        sc = scenes.random_scene(rng=rng, kind_weights={"board": 1.0})
        runs.append((MODALITIES[0], f"board-{k}", sc.surface, sc.tile_pose))
    runs += tile_runs(occluded_ids, n_occluded, MODALITIES[1])
    runs += tile_runs(painted_ids, n_painted, MODALITIES[2])
    return runs
