"""The Embree ray tracer: camera rays, hard shadows, mirror bounces, RGB888 out.

All rays go through Embree (``embreex``), batched: per batch of pixels there
is one Embree call for the camera rays, one per mirror bounce for all the
mirror rays still in flight, and one for all shadow rays of a bounce (split
by whole lights only when a call would exceed :data:`MAX_SHADOW_RAYS_PER_CALL`
rays). No call is ever made per pixel.

A pixel's colour depends only on the scene and the pixel: every step is an
element-wise float64 computation on that pixel's own rays, Embree answers
each ray on its own, and no reduction mixes pixels. So tracing any subset of
pixels gives exactly the colours of the full frame.
"""

import numpy as np
from embreex import rtcore_scene
from embreex.mesh_construction import TriangleMesh

from .colour import check_encoding, encode_radiance
from .counters import RayCounters
from .frame import EmbreeFrame, offset_distance
from .scene import Scene
from .validation import as_int_in_range

__all__ = [
    "Tracer",
    "MAX_SIZE",
    "MAX_REFLECTION_DEPTH",
    "DEFAULT_REFLECTION_DEPTH",
    "BATCH_PIXELS",
    "MAX_SHADOW_RAYS_PER_CALL",
]

#: Largest frame width or height (CONTRACT section 1).
MAX_SIZE = 8192

#: Largest mirror recursion depth accepted.
MAX_REFLECTION_DEPTH = 16

#: Mirror bounces followed by default.
DEFAULT_REFLECTION_DEPTH = 4

#: Pixels traced together (a 1024 x 1024 frame is one batch).
BATCH_PIXELS = 1 << 20

#: Most shadow rays handed to Embree in one call (lights are grouped up to this).
MAX_SHADOW_RAYS_PER_CALL = 1 << 22


def _dot(a, b):
    """Row-wise dot product of ``(N, 3)`` arrays, element-wise (no BLAS, no reordering)."""
    return a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1] + a[:, 2] * b[:, 2]


def _normalize(a):
    """Rows of ``a`` scaled to unit length (zero rows stay zero)."""
    n = np.sqrt(_dot(a, a))
    safe = np.where(n > 0.0, n, 1.0)
    return a / safe[:, None], n


class Tracer:
    """Render a :class:`~tracer.Scene` at ``width x height`` with Embree.

    Parameters
    ----------
    scene : Scene
        What to render.
    width, height : int
        Frame size in pixels, each in 1..8192.
    encoding : {'srgb', 'linear'}
        Transfer curve from linear radiance to 8-bit codes (CONTRACT section 2).
    reflection_depth : int
        Most mirror bounces followed, 0..16 (0: mirrors show only their
        local shading).

    Attributes
    ----------
    counters : RayCounters
        Rays cast by kind and NaN pixels, accumulated over all calls.
    frame : EmbreeFrame
        The float64 frame the scene is handed to Embree in.

    Raises
    ------
    TypeError
        If ``scene`` is not a Scene or a size is not an integer.
    ValueError
        If a size, the encoding or the depth is out of range.
    SceneError
        If the scene's coordinates cannot be represented for Embree.
    """

    def __init__(self, scene, width, height, encoding="srgb",
                 reflection_depth=DEFAULT_REFLECTION_DEPTH):
        if not isinstance(scene, Scene):
            raise TypeError(f"scene must be a tracer.Scene, got {type(scene).__name__}")
        self.scene = scene
        self.width = as_int_in_range("width", width, 1, MAX_SIZE)
        self.height = as_int_in_range("height", height, 1, MAX_SIZE)
        self.encoding = check_encoding(encoding)
        self.reflection_depth = as_int_in_range(
            "reflection_depth", reflection_depth, 0, MAX_REFLECTION_DEPTH
        )
        self.counters = RayCounters()
        self._ids_out = None  # collects ID words during trace_ids
        self.frame = frame = EmbreeFrame.for_scene(scene)

        # Geometry in frame coordinates (float64 for shading, float32 for Embree).
        vq = frame.to_frame(scene.vertices)
        live = scene.live_faces
        self._live = live
        tri = vq[scene.faces]
        self._v0 = tri[:, 0].copy()
        centroid = tri.mean(axis=1)
        rel = tri - centroid[:, None, :]
        self._extent = np.sqrt(np.max(np.sum(rel * rel, axis=2), axis=1))
        self._fn = scene.face_normals
        # Embree gets only the vertices the live triangles use, renumbered.
        used_ids, local = np.unique(scene.faces[live].reshape(-1), return_inverse=True)
        used = vq[used_ids]
        self._box_min = used.min(axis=0)
        self._box_max = used.max(axis=0)
        self._embree = rtcore_scene.EmbreeScene()
        self._embree_mesh = TriangleMesh(
            self._embree,
            np.ascontiguousarray(used, dtype=np.float32),
            np.ascontiguousarray(local.reshape(-1, 3), dtype=np.int32),
        )

        # Materials as arrays indexed by material id.
        mats = scene.materials
        self._mid = scene.material_ids
        self._kd = np.array([m.diffuse for m in mats])
        self._ks = np.array([m.specular for m in mats])
        self._exp = np.array([m.exponent for m in mats])
        self._refl = np.array([m.reflectivity for m in mats])
        self._emit = np.array([m.emission for m in mats])
        self._receives = np.array([m.receives_light for m in mats])
        self._has_spec = np.array([bool(np.any(m.specular > 0.0)) for m in mats])
        self._textured = [i for i, m in enumerate(mats) if m.texture is not None]
        self._smooth = np.array([m.smooth for m in mats]) & (scene.vertex_normals is not None)

        # Lights that can change a colour, in frame coordinates.
        self._lights = [
            (
                frame.to_frame(light.position),
                light.power,
                None
                if light.reference_distance is None
                else frame.length_to_frame(light.reference_distance),
            )
            for light in scene.lights
            if not light.is_dark
        ]
        self._shadows_needed = bool(self._lights) and bool(np.any(self._receives))
        self._reflections_needed = self.reflection_depth > 0 and bool(
            np.any(np.any(self._refl > 0.0, axis=1))
        )
        self._camera_q = frame.to_frame(scene.camera.position)

    # ------------------------------------------------------------------ API

    def trace(self, xs, ys):
        """Colours of the pixels ``(xs[i], ys[i])``.

        Parameters
        ----------
        xs, ys : array_like of int
            Pixel coordinates, same shape, ``0 <= xs < width``,
            ``0 <= ys < height``. Any subset, any order, repeats allowed.

        Returns
        -------
        numpy.ndarray
            ``uint32`` codes ``0xRRGGBB``, shape of ``xs``.

        Raises
        ------
        TypeError
            If the coordinates are not integers.
        ValueError
            If the shapes differ or a coordinate is out of range.
        """
        xs = np.asarray(xs)
        ys = np.asarray(ys)
        if xs.shape != ys.shape:
            raise ValueError(f"xs and ys must have the same shape, got {xs.shape} and {ys.shape}")
        for name, arr in (("xs", xs), ("ys", ys)):
            if arr.size and not np.issubdtype(arr.dtype, np.integer):
                raise TypeError(f"{name} must hold integers, got dtype {arr.dtype}")
        if xs.size:
            for name, arr, limit in (("xs", xs, self.width), ("ys", ys, self.height)):
                lo, hi = int(arr.min()), int(arr.max())
                if lo < 0 or hi >= limit:
                    raise ValueError(
                        f"{name} must be in 0..{limit - 1}, got values in {lo}..{hi}"
                    )
        shape = xs.shape
        fx = xs.reshape(-1).astype(np.int64)
        fy = ys.reshape(-1).astype(np.int64)
        out = np.empty(fx.size, dtype=np.uint32)
        for start in range(0, fx.size, BATCH_PIXELS):
            stop = min(start + BATCH_PIXELS, fx.size)
            radiance = self._radiance(fx[start:stop], fy[start:stop])
            codes, bad = encode_radiance(radiance, self.encoding)
            out[start:stop] = codes
            self.counters.nan_pixels += int(np.count_nonzero(bad))
        return out.reshape(shape)

    def __call__(self, xs, ys):
        """The same as :meth:`trace`: a tracer is a trace callback of ``golden.run``."""
        return self.trace(xs, ys)

    def trace_ids(self, xs, ys):
        """Colours and ID words of the pixels ``(xs[i], ys[i])``, with no extra ray.

        The ID word comes from the camera ray's hit (``docs/METHODS.md``
        section 4): bits 0-7 hold ``(material id + 1) mod 256`` (0: the ray hit
        nothing), bits 8-10 the quantised geometric normal of the hit facing
        the camera, ``1 + 2 * axis + (component < 0)`` for its largest
        component (``axis`` 0, 1, 2 for x, y, z; 0 on a miss), bits 11-15 zero.

        Returns
        -------
        colours : numpy.ndarray of uint32
            As :meth:`trace`.
        ids : numpy.ndarray of uint16
            ID words, shape of ``xs``.
        """
        self._ids_out = []
        try:
            colours = self.trace(xs, ys)
            ids = np.concatenate(self._ids_out) if self._ids_out else np.zeros(0, np.uint16)
        finally:
            self._ids_out = None
        return colours, ids.reshape(np.shape(colours))

    def render_ids(self):
        """The full frame and its ID words, ``(height, width)`` each."""
        ys, xs = np.indices((self.height, self.width))
        return self.trace_ids(xs, ys)

    def _primary_ids(self, n, pix, face, ng):
        """ID words of a batch from its camera rays' hits (see :meth:`trace_ids`)."""
        ids = np.zeros(n, dtype=np.uint16)
        mat = self._mid[face]
        axis = np.argmax(np.abs(ng), axis=1)
        neg = ng[np.arange(ng.shape[0]), axis] < 0.0
        ids[pix] = (((mat + 1) & 0xFF) | ((1 + 2 * axis + neg) << 8)).astype(np.uint16)
        self._ids_out.append(ids)

    def render(self):
        """The full frame.

        Returns
        -------
        numpy.ndarray
            ``(height, width)`` ``uint32`` codes ``0xRRGGBB``, row 0 the top.
        """
        ys, xs = np.indices((self.height, self.width))
        return self.trace(xs, ys)

    def radiance(self, xs, ys):
        """Linear float radiance of pixels (before clamping and encoding).

        Parameters
        ----------
        xs, ys : array_like of int
            Pixel coordinates (1-D, in range; not re-validated here).

        Returns
        -------
        numpy.ndarray
            ``(N, 3)`` float64.
        """
        return self._radiance(np.asarray(xs).reshape(-1), np.asarray(ys).reshape(-1))

    # ------------------------------------------------------------ internals

    def _intersect(self, origins, directions):
        """One Embree call: nearest hit of every ray. Returns (face, t, u, v)."""
        res = self._embree.run(
            np.ascontiguousarray(origins, dtype=np.float32),
            np.ascontiguousarray(directions, dtype=np.float32),
            output=1,
        )
        prim = res["primID"]
        hit = prim >= 0
        face = np.full(prim.shape, -1, dtype=np.int64)
        face[hit] = self._live[prim[hit]]
        return face, res["tfar"].astype(np.float64), res["u"], res["v"]

    def _occluded(self, origins, directions, tfar):
        """One Embree call: True where something lies within ``tfar`` along the ray."""
        res = self._embree.run(
            np.ascontiguousarray(origins, dtype=np.float32),
            np.ascontiguousarray(directions, dtype=np.float32),
            dists=np.ascontiguousarray(tfar, dtype=np.float32),
            query="OCCLUDED",
        )
        return res == 0

    def _box_start(self, origin, d):
        """Distance along each camera ray to just before the geometry's bounding box.

        Starting camera rays there keeps float32 origins close to the
        geometry when the camera is far from it. Slab test per axis on 1-D
        arrays; ``fmax``/``fmin`` skip the NaN of ``0 / 0`` (a ray parallel to
        a slab and starting on its plane).
        """
        n = d.shape[0]
        enter = np.full(n, -np.inf)
        leave = np.full(n, np.inf)
        with np.errstate(divide="ignore", invalid="ignore"):
            for k in range(3):
                dk = np.ascontiguousarray(d[:, k])
                ok = np.ascontiguousarray(origin[:, k])
                t1 = (self._box_min[k] - ok) / dk
                t2 = (self._box_max[k] - ok) / dk
                enter = np.fmax(enter, np.fmin(t1, t2))
                leave = np.fmin(leave, np.fmax(t1, t2))
        start = enter - 1e-3 * (1.0 + enter)
        return np.where((enter > 0.0) & (enter <= leave) & (start > 0.0), start, 0.0)

    def _radiance(self, xs, ys):
        # NaN and infinity are legal intermediate values here: they are mapped to
        # NAN_COLOUR and counted when encoded, so numpy need not warn about them.
        with np.errstate(over="ignore", invalid="ignore"):
            return self._radiance_unchecked(xs, ys)

    def _radiance_unchecked(self, xs, ys):
        n = xs.size
        rad = np.zeros((n, 3))
        if n == 0:
            return rad
        d = self.scene.camera.ray_directions(xs, ys, self.width, self.height)
        o = np.broadcast_to(self._camera_q, (n, 3)).copy()
        t0 = self._box_start(o, d)
        start = o + t0[:, None] * d
        w = np.ones((n, 3))
        pix = np.arange(n)
        self.counters.primary += n
        self.counters.pixels += n
        bounce = 0
        background = self.scene.background
        while True:
            face, t_embree, u, v = self._intersect(start, d)
            t_embree = t_embree + t0
            miss = face < 0
            if np.any(miss):
                rad[pix[miss]] += w[miss] * background
            hit = ~miss
            if not np.any(hit):
                if bounce == 0 and getattr(self, "_ids_out", None) is not None:
                    self._ids_out.append(np.zeros(n, dtype=np.uint16))
                break
            pix, o, d, w = pix[hit], o[hit], d[hit], w[hit]
            face, t_embree, u, v = face[hit], t_embree[hit], u[hit], v[hit]
            q, t, ng, ns, mat = self._hit_geometry(o, d, face, t_embree, u, v)
            if bounce == 0 and getattr(self, "_ids_out", None) is not None:
                self._primary_ids(n, pix, face, ng)
            local, kd = self._local_shading(q, d, ng, ns, mat, face, t, u, v)
            rad[pix] += w * local
            if bounce >= self.reflection_depth or not self._reflections_needed:
                break
            w = w * self._refl[mat]
            go = np.any(w > 0.0, axis=1)
            if not np.any(go):
                break
            pix, d, w, q, t, ng, ns, face = (
                pix[go], d[go], w[go], q[go], t[go], ng[go], ns[go], face[go]
            )
            r = d - (2.0 * _dot(d, ns))[:, None] * ns
            below = _dot(r, ng) <= 0.0
            if np.any(below):
                rg = d - (2.0 * _dot(d, ng))[:, None] * ng
                r = np.where(below[:, None], rg, r)
            d, _ = _normalize(r)
            eps = offset_distance(q, self._extent[face], t)
            o = q + eps[:, None] * ng
            start = o
            t0 = np.zeros(pix.size)
            self.counters.reflection += pix.size
            bounce += 1
        return rad

    def _hit_geometry(self, o, d, face, t_embree, u, v):
        """Hit point (float64, on the triangle's plane), normals and material ids."""
        fn = self._fn[face]
        denom = _dot(d, fn)
        with np.errstate(divide="ignore", invalid="ignore"):
            t_plane = _dot(self._v0[face] - o, fn) / denom
        # The float64 plane solution is exact where well conditioned; where the ray
        # grazes the plane (or the two disagree grossly) Embree's own distance is kept.
        good = (
            np.isfinite(t_plane)
            & (np.abs(denom) > 1e-9)
            & (np.abs(t_plane - t_embree) <= 1e-3 * (1.0 + np.abs(t_embree)))
        )
        t = np.where(good, t_plane, t_embree)
        q = o + t[:, None] * d
        ng = np.where((denom > 0.0)[:, None], -fn, fn)
        mat = self._mid[face]
        ns = ng
        smooth = self._smooth[mat]
        if np.any(smooth):
            idx = np.flatnonzero(smooth)
            vn = self.scene.vertex_normals[self.scene.faces[face[idx]]]
            uu = u[idx].astype(np.float64)[:, None]
            vv = v[idx].astype(np.float64)[:, None]
            interp = (1.0 - uu - vv) * vn[:, 0] + uu * vn[:, 1] + vv * vn[:, 2]
            interp, length = _normalize(interp)
            ngi = ng[idx]
            interp = np.where((length > 0.0)[:, None], interp, ngi)
            interp = np.where((_dot(interp, ngi) < 0.0)[:, None], -interp, interp)
            ns = ng.copy()
            ns[idx] = interp
        return q, t, ng, ns, mat

    def _diffuse_colours(self, q, mat, face, u, v):
        kd = self._kd[mat]
        for m in self._textured:
            sel = mat == m
            if not np.any(sel):
                continue
            texture = self.scene.materials[m].texture
            if hasattr(texture, "at_hits"):  # a mesh file's own colours (tracer.mesh_visuals)
                kd[sel] = texture.at_hits(face[sel], u[sel], v[sel])
                continue
            pts = self.frame.from_frame(q[sel])
            col = np.asarray(texture(pts), dtype=np.float64)
            if col.shape != (pts.shape[0], 3):
                raise ValueError(
                    f"texture of material {m} returned shape {col.shape}, "
                    f"expected ({pts.shape[0]}, 3)"
                )
            kd[sel] = col
        return kd

    def _local_shading(self, q, d, ng, ns, mat, face, t, u, v):
        """Emission, ambient and direct light (with shadow rays) at the hits."""
        kd = self._diffuse_colours(q, mat, face, u, v)
        local = self._emit[mat] + self.scene.ambient * kd
        if not self._shadows_needed:
            return local, kd
        recv = np.flatnonzero(self._receives[mat])
        if recv.size == 0:
            return local, kd
        qr, ngr, nsr, kdr, matr = q[recv], ng[recv], ns[recv], kd[recv], mat[recv]
        eps = offset_distance(qr, self._extent[face[recv]], t[recv])
        origin = qr + eps[:, None] * ngr
        view = -d[recv]
        spec = self._ks[matr]
        expo = self._exp[matr]
        has_spec = self._has_spec[matr]
        direct = np.zeros((recv.size, 3))

        # Group consecutive lights so no Embree call exceeds the ray budget.
        pending = []
        budget = 0
        groups = []
        for light in self._lights:
            if pending and budget + recv.size > MAX_SHADOW_RAYS_PER_CALL:
                groups.append(pending)
                pending, budget = [], 0
            pending.append(light)
            budget += recv.size
        if pending:
            groups.append(pending)

        # Structure-of-arrays copies: contiguous per-component rows are much
        # faster than strided columns in the per-light loop below.
        ox, oy, oz = (np.ascontiguousarray(c) for c in origin.T)
        gx, gy, gz = (np.ascontiguousarray(c) for c in ngr.T)
        sx, sy, sz = (np.ascontiguousarray(c) for c in nsr.T)
        for group in groups:
            cands = []
            for pos, power, ref in group:
                lx, ly, lz = pos[0] - ox, pos[1] - oy, pos[2] - oz
                dist = np.sqrt(lx * lx + ly * ly + lz * lz)
                ok = dist > 0.0
                safe = np.where(ok, dist, 1.0)
                lx, ly, lz = lx / safe, ly / safe, lz / safe
                cs = sx * lx + sy * ly + sz * lz
                ok &= (gx * lx + gy * ly + gz * lz > 0.0) & (cs > 0.0)
                cand = np.flatnonzero(ok)
                ldir = np.stack([lx[cand], ly[cand], lz[cand]], axis=1)
                cands.append((cand, ldir, dist[cand], cs[cand], power, ref))
            total = sum(c[0].size for c in cands)
            if total == 0:
                continue
            occluded = self._occluded(
                np.concatenate([origin[c[0]] for c in cands]),
                np.concatenate([c[1] for c in cands]),
                np.concatenate([np.maximum(c[2] - eps[c[0]], 0.0) for c in cands]),
            )
            self.counters.shadow += total
            at = 0
            for cand, ldir, dist, cs, power, ref in cands:
                lit = ~occluded[at:at + cand.size]
                at += cand.size
                idx = cand[lit]
                if idx.size == 0:
                    continue
                ldir, dist, cs = ldir[lit], dist[lit], cs[lit]
                e = np.broadcast_to(power, (idx.size, 3))
                if ref is not None:
                    e = e * ((ref / dist) ** 2)[:, None]
                term = kdr[idx] * cs[:, None]
                sp = np.flatnonzero(has_spec[idx])
                if sp.size:
                    h, _ = _normalize(ldir[sp] + view[idx[sp]])
                    ndh = np.maximum(_dot(nsr[idx[sp]], h), 0.0)
                    term[sp] += spec[idx[sp]] * np.power(ndh, expo[idx[sp]])[:, None]
                direct[idx] += e * term
        local[recv] += direct
        return local, kd
