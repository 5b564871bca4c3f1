"""Triangulated surfaces of the penetrator's shell and foot, with gmsh.

Each part is a solid of revolution: its meridian section (the profile curve,
closing radii and the axis) is revolved by 2 pi about the z axis with gmsh's
OpenCASCADE kernel, and the boundary of the solid is meshed with gmsh's
Frontal-Delaunay algorithm (serial, so the same input gives the same mesh).
The triangle size follows the chord-deviation rule: a flat triangle of edge h
on a surface of smallest curvature radius rho deviates from it by about
h^2 / (8 rho), so h = sqrt(C * dev * rho) (capped), where dev is the allowed
deviation; rho shrinks towards the cone's apex, so the foot is graded there.
After meshing, the nodes of the lateral surface are put back on the exact
analytic profile (gmsh's spline through the profile is only an approximation),
the triangles are oriented outward, the surface is checked to be closed, and
the largest deviation from the analytic surface is measured; if it exceeds the
allowed one, the mesh is refined and made again.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from burrow.config import ConfigError

from . import structured
from .profile import MM, Penetrator

PARTS = ("shell", "foot")

# Defaults (the schema config/schema/meshes.yaml documents them). The two sizes
# that refer to the grains are None = sized to the scale's own grains
# (:func:`grain_sizes`); without a sample setting they fall back to the paper's.
DEFAULTS = {
    "smallest_particle_radius_mm": None,
    "max_deviation_fraction": 0.02,
    "max_element_size_mm": None,
    "min_element_size_mm": 0.05,
    "tip_z_m": 0.0,
}
#: how the shell's lateral surface is triangulated (meshes.shell_mesh; meshes/structured.py):
#: frontal = gmsh's Frontal-Delaunay, near-equilateral triangles of the smaller of the two
#: chord-rule sizes; structured = a transfinite grid of parallels and meridians, each step
#: sized on its own (2.2-2.8 x fewer triangles on the paper's shells, same deviation limit)
SHELL_MESHES = ("frontal", "structured")
DEFAULT_SHELL_MESH = "frontal"
# the paper's bed: Ottawa F65 x 25, fines cut at 0.15 mm (unscaled)
PAPER_SMALLEST_RADIUS_MM = 25 * 0.15 / 2
# a triangle no longer than the smallest grain's diameter (LIGGGHTS bins the
# triangles with the grains; longer ones only cost neighbour-list work)
ELEMENTS_PER_SMALLEST_DIAMETER = 1.0


def grain_sizes(sample_cfg: dict | None) -> dict:
    """The grain-referred mesh sizes of a scale: its smallest particle radius
    (the scaled PSD's smallest size after the fines cut) and the largest
    triangle (one smallest diameter)."""
    if sample_cfg:
        from burrow import psd as psdmod
        p = psdmod.scaled(float(sample_cfg["psd_scale_factor"]), sample_cfg.get("truncate_below_mm"))
        r_min = 0.5 * p.d_min_mm
    else:
        r_min = PAPER_SMALLEST_RADIUS_MM
    return {"smallest_particle_radius_mm": r_min,
            "max_element_size_mm": 2.0 * r_min / ELEMENTS_PER_SMALLEST_DIAMETER}
# h = sqrt(C dev rho): C = 8 puts the edge midpoints at dev; 4 leaves room for
# the triangles' interiors and for edges longer than the size asked for.
_SIZE_CONSTANT = 4.0
_MAX_TRIES = 6
# size-constant factor of a retry after gmsh returned a surface that is not closed
_OPEN_RETRY_FACTOR = 0.93
# points per smooth profile piece that gmsh's spline passes through
_SPLINE_POINTS = 161


def settings(meshes_cfg: dict | None, sample_cfg: dict | None = None) -> dict:
    """Mesh settings with defaults filled in, checked (ConfigError on bad input).

    Sizes left None are sized to the grains of ``sample_cfg`` (the scale's
    sample settings), so each scale's meshes are as fine as its grains need."""
    given = dict(meshes_cfg or {})
    shell_mesh = given.pop("shell_mesh", None) or DEFAULT_SHELL_MESH
    if shell_mesh not in SHELL_MESHES:
        raise ConfigError(f"meshes.shell_mesh: must be one of {', '.join(SHELL_MESHES)} (got {shell_mesh!r})")
    unknown = sorted(set(given) - set(DEFAULTS))
    if unknown:
        raise ConfigError(f"meshes.{unknown[0]}: unknown setting (allowed keys: "
                          f"{', '.join(sorted([*DEFAULTS, 'shell_mesh']))})")
    m = dict(DEFAULTS)
    m.update({k: v for k, v in given.items() if v is not None})
    if m["smallest_particle_radius_mm"] is None or m["max_element_size_mm"] is None:
        derived = grain_sizes(sample_cfg)
        if m["smallest_particle_radius_mm"] is None:
            m["smallest_particle_radius_mm"] = derived["smallest_particle_radius_mm"]
        if m["max_element_size_mm"] is None:
            m["max_element_size_mm"] = 2.0 * m["smallest_particle_radius_mm"] / ELEMENTS_PER_SMALLEST_DIAMETER
    for key in DEFAULTS:
        v = m[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ConfigError(f"meshes.{key}: must be a finite number (got {v!r})")
    for key in ("smallest_particle_radius_mm", "max_element_size_mm", "min_element_size_mm"):
        if m[key] <= 0:
            raise ConfigError(f"meshes.{key}: must be > 0 (got {m[key]:g})")
    if not 0 < m["max_deviation_fraction"] <= 1:
        raise ConfigError(f"meshes.max_deviation_fraction: must be in (0, 1] (got {m['max_deviation_fraction']:g})")
    if not m["min_element_size_mm"] < m["max_element_size_mm"]:
        raise ConfigError(
            f"meshes.min_element_size_mm: must be < meshes.max_element_size_mm = "
            f"{m['max_element_size_mm']:g} (got {m['min_element_size_mm']:g})")
    m["shell_mesh"] = shell_mesh
    return m


def deviation_limit(m: dict) -> float:
    """The allowed deviation from the exact surface (m)."""
    return m["max_deviation_fraction"] * m["smallest_particle_radius_mm"] * MM


@dataclass
class Surface:
    """A closed triangulated surface: nodes (N, 3) in m, triangles (M, 3), outward."""

    case: str
    part: str
    nodes: np.ndarray
    triangles: np.ndarray
    lateral: np.ndarray          # bool per triangle: on the lateral (curved) surface
    max_deviation: float         # m, measured against the analytic surface
    deviation_limit: float       # m


# ---------------------------------------------------------------------------
# the part's meridian section
# ---------------------------------------------------------------------------
class _Part:
    """z range, r(z), dr/dz and kinks of one part, in the chamber frame."""

    def __init__(self, p: Penetrator, part: str):
        self.p, self.part = p, part
        if part == "shell":
            self.z0, self.z1 = p.z_joint, p.z_top
            self.breaks = [self.z0 + b for b in p.shell_breaks()]
            self.straight = p.shape == "cylinder" or (p.shape == "profile" and p.interpolation == "linear")
        elif part == "foot":
            self.z0, self.z1 = p.tip_z, p.z_joint
            self.breaks = [self.z0, self.z1]
            self.straight = True
        else:
            raise ValueError(f"part must be one of {PARTS} (got {part!r})")
        # exact end radii (the foot's tip is on the axis)
        self.r0 = float(self.radius(self.z0))
        self.r1 = float(self.radius(self.z1))
        zz = np.linspace(self.z0, self.z1, 4001)
        self._rho_m = self._meridional_radius(zz)
        # plain lists for the size callback (called ~1e5 times by gmsh)
        self._stretch = np.sqrt(1 + self.slope(zz) ** 2).tolist()
        self._rho_list = np.minimum(self._rho_m, 1e300).tolist()
        self._dz = (zz[-1] - zz[0]) / (len(zz) - 1)

    def radius(self, z):
        z = np.asarray(z, dtype=float)
        if self.part == "shell":
            return self.p.shell_radius(np.clip(z - self.z0, 0.0, self.p.ls))
        return self.p.foot_radius(np.clip(z - self.z0, 0.0, self.p.lc))

    def slope(self, z):
        z = np.asarray(z, dtype=float)
        if self.part == "shell":
            return self.p.shell_slope(np.clip(z - self.z0, 0.0, self.p.ls))
        return np.full_like(z, self.p.r_bottom / self.p.lc)

    def _meridional_radius(self, zz):
        """Curvature radius of the profile curve along z (inf where straight)."""
        if self.straight:
            return np.full_like(zz, np.inf)
        s = self.slope(zz)
        d2 = np.gradient(s, zz)
        kappa = np.abs(d2) / (1 + s * s) ** 1.5
        return np.where(kappa > 0, 1.0 / np.maximum(kappa, 1e-300), np.inf)

    def min_curvature_radius(self, r: float, z: float) -> float:
        """Smallest principal curvature radius of the lateral surface at (r, z).

        The circumferential one is r sqrt(1 + R'^2), the meridional one that of
        the profile curve; both from the 4001-point table (nearest entry).
        """
        i = min(max(int(round((z - self.z0) / self._dz)), 0), len(self._rho_list) - 1)
        return min(r * self._stretch[i], self._rho_list[i])


# ---------------------------------------------------------------------------
# gmsh
# ---------------------------------------------------------------------------
def _gmsh_mesh(part: _Part, m: dict, size_constant: float, dev: float, sweep: float = 2 * math.pi):
    """Mesh the part's boundary with gmsh; return nodes, triangles, lateral flags.

    ``sweep`` < 2 pi (a cut domain, burrow/symmetry.py) revolves the section from
    the x-z half-plane (y = 0, x >= 0) by that angle only, and leaves the two cut
    faces on the mirror planes out: the surface is open along the cut."""
    import gmsh

    hmax = m["max_element_size_mm"] * MM
    hmin = m["min_element_size_mm"] * MM

    def h_lateral(r, z):
        rho = part.min_curvature_radius(r, z)
        return min(hmax, max(hmin, math.sqrt(size_constant * dev * rho)))

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add(f"{part.p.name}_{part.part}")
        occ = gmsh.model.occ
        z0, z1 = part.z0, part.z1
        axis_bottom = occ.addPoint(0, 0, z0)
        axis_top = occ.addPoint(0, 0, z1)
        # the lateral profile, piece by piece between kinks
        curves = []
        start = axis_bottom if part.r0 == 0 else occ.addPoint(part.r0, 0, z0)
        if part.r0 > 0:
            curves.append(occ.addLine(axis_bottom, start))
        prev = start
        for za, zb in zip(part.breaks[:-1], part.breaks[1:]):
            end = occ.addPoint(float(part.radius(zb)), 0, zb) if zb < z1 else occ.addPoint(part.r1, 0, z1)
            if part.straight:
                curves.append(occ.addLine(prev, end))
            else:
                zz = np.linspace(za, zb, _SPLINE_POINTS)[1:-1]
                inner = [occ.addPoint(float(r), 0, float(z)) for r, z in zip(part.radius(zz), zz)]
                curves.append(occ.addSpline([prev] + inner + [end]))
            prev = end
        curves.append(occ.addLine(prev, axis_top))
        curves.append(occ.addLine(axis_top, axis_bottom))
        face = occ.addPlaneSurface([occ.addCurveLoop(curves)])
        structured_shell = part.part == "shell" and m.get("shell_mesh") == "structured"
        if structured_shell:  # in pieces of at most a quarter turn (four-cornered faces)
            structured.revolve(occ, face, sweep)
        else:
            occ.revolve([(2, face)], 0, 0, 0, 0, 0, 1, sweep)
        occ.synchronize()
        vols = gmsh.model.getEntities(3)
        if len(vols) != (structured.pieces(sweep) if structured_shell else 1):
            raise RuntimeError(f"gmsh made {len(vols)} volumes for {part.p.name} {part.part}")
        surfaces = [t for _, t in gmsh.model.getBoundary(vols, oriented=False)]
        if sweep < 2 * math.pi - 1e-12:
            surfaces = [t for t in surfaces if not _on_mirror_plane(t, part)]
        discs = {}
        for t in surfaces:
            if gmsh.model.getType(2, t) == "Plane":   # a closing disc
                bb = gmsh.model.getBoundingBox(2, t)
                zc = 0.5 * (bb[2] + bb[5])
                discs[t] = h_lateral(part.r0 if abs(zc - z0) < abs(zc - z1) else part.r1,
                                     z0 if abs(zc - z0) < abs(zc - z1) else z1)

        def size(dim, tag, x, y, z, lc):
            if dim == 2 and tag in discs:
                return discs[tag]
            return h_lateral(math.hypot(x, y), min(max(z, z0), z1))

        for name, value in (("Mesh.MeshSizeFromPoints", 0), ("Mesh.MeshSizeFromCurvature", 0),
                            ("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.Algorithm", 6),
                            ("Mesh.MeshSizeMin", hmin), ("Mesh.MeshSizeMax", hmax)):
            gmsh.option.setNumber(name, value)
        gmsh.model.mesh.setSizeCallback(size)
        if structured_shell:
            # the deviation limit shared by the two directions (all of it around a straight
            # profile); the retries' smaller size constant shrinks both steps alike
            share = (1.0 if part.straight else 0.5) * size_constant / _SIZE_CONSTANT
            per_piece, steps = structured.counts(part, m, dev, share, sweep)
            structured.set_transfinite(gmsh, [t for t in surfaces if t not in discs], part, per_piece, steps)
        gmsh.model.mesh.generate(2)

        tags, coords, _ = gmsh.model.mesh.getNodes()
        coords = coords.reshape(-1, 3)
        index = {int(t): i for i, t in enumerate(tags)}
        tris, lateral = [], []
        for t in sorted(surfaces):
            etypes, _, enodes = gmsh.model.mesh.getElements(2, t)
            for et, en in zip(etypes, enodes):
                if et != 2:
                    raise RuntimeError(f"gmsh made non-triangle elements (type {et}) on surface {t}")
                tri = np.array([index[int(n)] for n in en], dtype=np.int64).reshape(-1, 3)
                tris.append(tri)
                lateral.append(np.full(len(tri), t not in discs))
        tris = np.vstack(tris)
        lateral = np.concatenate(lateral)
    finally:
        gmsh.finalize()
    # keep only the nodes the triangles use, numbered in order of first use
    used, first = np.unique(tris.ravel(), return_index=True)
    order = used[np.argsort(first)]
    renum = np.full(len(coords), -1, dtype=np.int64)
    renum[order] = np.arange(len(order))
    return coords[order].copy(), renum[tris], lateral


def _on_mirror_plane(tag: int, part: _Part) -> bool:
    """A planar face of the revolved solid that lies in the plane x = 0 or y = 0 (a cut face)."""
    import gmsh

    if gmsh.model.getType(2, tag) != "Plane":
        return False
    bb = gmsh.model.getBoundingBox(2, tag)
    tol = 1e-6 * max(1.0, part.z1 - part.z0)   # gmsh pads bounding boxes by 1e-7
    return (max(abs(bb[0]), abs(bb[3])) < tol) or (max(abs(bb[1]), abs(bb[4])) < tol)


def _snap(nodes: np.ndarray, tris: np.ndarray, lateral: np.ndarray, part: _Part) -> None:
    """Put the lateral surface's nodes on the exact profile r = R(z) (in place)."""
    ids = np.unique(tris[lateral].ravel())
    x, y, z = nodes[ids, 0], nodes[ids, 1], nodes[ids, 2]
    r = np.hypot(x, y)
    R = part.radius(z)
    scale = np.where(r > 0, R / np.where(r > 0, r, 1.0), 1.0)
    nodes[ids, 0] = x * scale
    nodes[ids, 1] = y * scale
    # the end rims lie exactly in the end planes
    for zend in (part.z0, part.z1):
        near = np.abs(nodes[:, 2] - zend) < 1e-9 * max(1.0, part.z1 - part.z0)
        nodes[near, 2] = zend


class OpenSurfaceError(RuntimeError):
    """gmsh returned a surface that is not closed (an edge in other than two triangles)."""


def orient_outward(nodes: np.ndarray, tris: np.ndarray, open_ok: bool = False) -> np.ndarray:
    """Orient a closed surface's triangles consistently, normals outward.

    Raises RuntimeError if the surface is not closed (every edge in exactly two
    triangles) or not orientable. ``open_ok``: a surface cut open on mirror
    planes through the axis (edges in one triangle allowed on the cut); its
    signed volume (the faces on the planes through the origin add nothing to
    it) still gives the side that is out.
    """
    tris = tris.copy()
    n = len(tris)
    edges = np.sort(np.stack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]], axis=1), axis=2)
    flat = edges.reshape(-1, 2)
    _, inv, counts = np.unique(flat, axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    bad = (counts > 2) | (counts < 1) if open_ok else counts != 2
    if np.any(bad):
        raise OpenSurfaceError(f"surface not closed: {int(np.sum(bad))} edges not shared by exactly two triangles")
    # the two triangles of every edge shared by two (a cut's edges have one)
    owner = np.argsort(inv, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    shared = starts[counts == 2]
    pair = np.column_stack([owner[shared] // 3, owner[shared + 1] // 3])
    nbrs = [[] for _ in range(n)]
    for a, b in pair:
        nbrs[a].append(b)
        nbrs[b].append(a)

    def directed(t):
        v = tris[t]
        return {(v[0], v[1]), (v[1], v[2]), (v[2], v[0])}

    done = np.zeros(n, dtype=bool)
    for seed in range(n):
        if done[seed]:
            continue
        done[seed] = True
        stack = [seed]
        while stack:
            t = stack.pop()
            dt = directed(t)
            for s in nbrs[t]:
                ds = directed(s)
                consistent = not (dt & ds)  # a shared edge must run opposite ways
                if done[s]:
                    if not consistent:
                        raise RuntimeError("surface not orientable")
                    continue
                if not consistent:
                    tris[s] = tris[s, [0, 2, 1]]
                done[s] = True
                stack.append(s)
    if signed_volume(nodes, tris) < 0:
        tris = tris[:, [0, 2, 1]]
    return tris


def signed_volume(nodes: np.ndarray, tris: np.ndarray) -> float:
    """Enclosed volume by the divergence theorem (positive for outward normals)."""
    a, b, c = nodes[tris[:, 0]], nodes[tris[:, 1]], nodes[tris[:, 2]]
    return float(np.sum(np.einsum("ij,ij->i", a, np.cross(b, c))) / 6.0)


def max_deviation(nodes: np.ndarray, tris: np.ndarray, lateral: np.ndarray, part: _Part,
                  subdivisions: int = 8) -> float:
    """Largest distance (m) from the mesh to the analytic surface.

    Points on a barycentric grid of every lateral triangle are measured against
    the profile curve r = R(z) along its normal, |r - R(z)| / sqrt(1 + R'(z)^2)
    (exact for straight profiles; for curved ones the error is of order
    d^2 / rho, below 1e-9 m here); the disc triangles against their planes.
    """
    k = subdivisions
    bary = np.array([(i / k, j / k, 1 - (i + j) / k) for i in range(k + 1) for j in range(k + 1 - i)])
    pts = np.einsum("pk,tkd->tpd", bary, nodes[tris[lateral]]).reshape(-1, 3)
    r = np.hypot(pts[:, 0], pts[:, 1])
    z = np.clip(pts[:, 2], part.z0, part.z1)
    dist = np.abs(r - part.radius(z)) / np.sqrt(1.0 + part.slope(z) ** 2)
    dev = float(dist.max()) if len(dist) else 0.0
    disc_nodes = nodes[np.unique(tris[~lateral].ravel())]
    if len(disc_nodes):
        dz = np.minimum(np.abs(disc_nodes[:, 2] - part.z0), np.abs(disc_nodes[:, 2] - part.z1))
        dev = max(dev, float(dz.max()))
    return dev


def mesh_part(p: Penetrator, part: str, meshes_cfg: dict | None = None, symmetry: str = "full") -> Surface:
    """Mesh one part ('shell' or 'foot') of a case, refined until it meets the deviation rule;
    in a cut domain (``symmetry`` half or quarter) only the part in the wedge, open along the cut."""
    from burrow import symmetry as sym

    m = settings(meshes_cfg)
    sweep = sym.angle(symmetry)
    cut = symmetry != sym.DEFAULT
    dev = deviation_limit(m)
    geo = _Part(p, part)
    c = _SIZE_CONSTANT
    got, open_error = None, None
    for _ in range(_MAX_TRIES):
        nodes, tris, lateral = _gmsh_mesh(geo, m, c, dev, sweep)
        _snap(nodes, tris, lateral, geo)
        if cut:  # nodes on the mirror planes exactly on them (gmsh's cos(pi/2) is 6e-17)
            scale = max(geo.r0, geo.r1, 1e-3)
            nodes[np.abs(nodes[:, 0]) < 1e-12 * scale, 0] = 0.0
            nodes[np.abs(nodes[:, 1]) < 1e-12 * scale, 1] = 0.0
        try:
            tris = orient_outward(nodes, tris, open_ok=cut)
        except OpenSurfaceError as e:
            # gmsh now and then folds the fan of triangles around the cone's apex (an edge
            # in four triangles) for some sizes; a slightly finer size meshes it cleanly
            open_error = e
            c *= _OPEN_RETRY_FACTOR
            continue
        got = max_deviation(nodes, tris, lateral, geo)
        if got <= dev:
            return Surface(p.name, part, nodes, tris, lateral, got, dev)
        c *= 0.9 * dev / got
    if got is None:
        raise RuntimeError(
            f"{p.name} {part}: gmsh returned a surface that is not closed at every one of "
            f"{_MAX_TRIES} sizes tried ({open_error}); change meshes.max_deviation_fraction "
            f"or meshes.min_element_size_mm")
    raise RuntimeError(
        f"{p.name} {part}: mesh deviates {got / MM:.4f} mm from the exact surface after "
        f"{_MAX_TRIES} refinements (limit {dev / MM:.4f} mm); lower meshes.min_element_size_mm "
        f"or raise meshes.max_element_size_mm")


# ---------------------------------------------------------------------------
# measures of a surface
# ---------------------------------------------------------------------------
def triangle_angles_deg(nodes: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """(M, 3) interior angles of every triangle, degrees."""
    p = nodes[tris]
    out = np.empty((len(tris), 3))
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        v = p[:, (k + 2) % 3] - p[:, k]
        cosang = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        out[:, k] = np.degrees(np.arccos(np.clip(cosang, -1, 1)))
    return out


def area(nodes: np.ndarray, tris: np.ndarray) -> float:
    a, b, c = nodes[tris[:, 0]], nodes[tris[:, 1]], nodes[tris[:, 2]]
    return float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())


def edge_lengths(nodes: np.ndarray, tris: np.ndarray) -> np.ndarray:
    p = nodes[tris]
    return np.linalg.norm(p - np.roll(p, -1, axis=1), axis=2).ravel()


# ---------------------------------------------------------------------------
# STL
# ---------------------------------------------------------------------------
def stl_text(surface: Surface) -> str:
    """ASCII STL, metres, fixed formatting (the same mesh gives the same bytes)."""
    nodes, tris = surface.nodes, surface.triangles
    a, b, c = nodes[tris[:, 0]], nodes[tris[:, 1]], nodes[tris[:, 2]]
    nrm = np.cross(b - a, c - a)
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    name = f"{surface.case}_{surface.part}"
    lines = [f"solid {name}"]
    f = "{:.9e} {:.9e} {:.9e}".format
    for k in range(len(tris)):
        lines.append(f"  facet normal {f(*nrm[k])}")
        lines.append("    outer loop")
        for v in (a[k], b[k], c[k]):
            lines.append(f"      vertex {f(*v)}")
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    # "-0.000000000e+00" and "0.000000000e+00" are the same number; write one
    return "\n".join(lines).replace("-0.000000000e+00", "0.000000000e+00") + "\n"
