"""Float64 NumPy triangle rasterizer that reproduces Mesa llvmpipe's coverage decisions.

One module of about 480 lines on purpose: clipping, snapping, the fill rule and depth are one algorithm
that must match llvmpipe decision for decision, and reading it in one place is how it is checked.

The reference renderer diffs GPU images pixel by pixel, so coverage copies what llvmpipe
(checked against Mesa 22.3 llvmpipe through moderngl/EGL) actually does, while depth and
the interpolation weights are computed in float64:

* Clipping, as gallium's ``draw`` module does it for llvmpipe (no guard band): a vertex
  is outside a plane when ``x > w``, ``x + w < 0``, ``y > w``, ``y + w < 0``,
  ``z + w < 0`` or ``z > w``.  A triangle with all three vertices outside one plane is
  dropped; any other triangle with an outside vertex is Sutherland-Hodgman clipped in
  clip space, plane by plane in that order, against only the planes some vertex is
  outside of.  A new vertex is interpolated from the outside vertex towards the inside
  one (so an edge shared by two triangles clips identically) and carries barycentric
  weights of the original three vertices; the polygon is drawn as the fan
  ``(0, i-1, i)``.  x/y are clipped geometrically too, which also bounds every window
  coordinate to the viewport.
* Viewport: ``x_w = (x/w + 1) * W/2``, ``y_w = (y/w + 1) * H/2`` (y up),
  ``z_w = z/w * 0.5 + 0.5``.  Rows are flipped at the end so row 0 is the top.
* Snapping: coverage, facing and culling use window positions snapped to 1/256 pixel,
  ``X = rint((x_w - 0.5) * 256)`` (half to even), so pixel centres are multiples of 256
  and every edge test is exact int64 arithmetic.  To land on the same 1/256 step as
  llvmpipe, the clip decisions, clip points and this viewport transform are replayed in
  float32 the way llvmpipe evaluates them (``fma(x * (1/w), W/2, W/2)`` for shader
  vertices, unfused for clip-made ones; the fused form assumes an FMA-capable CPU and
  only matters when W/2 or H/2 is not a power of two).  In float64 one vertex of a
  20k-triangle sphere snapped to the other side of a half step and flipped a pixel.
  Probing showed the 8 subpixel bits: a vertical left edge at ``x = 2.5 + 0.49/256``
  still draws the column whose centre is 2.5, at ``2.5 + 0.51/256`` it does not.
* Facing: sign of the snapped signed area ``(x1-x0)(y2-y0) - (x2-x0)(y1-y0)`` in y-up
  window coordinates; positive (CCW) is front.  Zero snapped area draws nothing.
* Fill convention, found by rendering triangles whose edges pass exactly through pixel
  centres into a small FBO: in GL's y-up window coordinates llvmpipe draws centres on
  **left** edges and on horizontal **bottom** edges (interior above) and skips centres
  on right edges and horizontal top edges, for CCW and CW triangles alike.  In the
  returned top-row-first arrays that is the familiar D3D *top-left* rule.  For a CCW
  edge ``a -> b`` with ``d = b - a``, a centre on the edge is inside iff ``d.y < 0`` or
  ``d.y == 0 and d.x > 0``.
* Interpolation at pixel centres uses the unsnapped float64 window positions (as
  llvmpipe builds its planes from float positions): depth linearly in screen space,
  the weights perspective-correctly (``lambda_i / w_i``, normalised).  Depth is clamped
  to [0, 1] and tested LESS against a buffer cleared to 1.0; on equal depth the earlier
  triangle wins.

Known differences: depth is compared in float64, while the GPU compares values stored in
its depth format (24-bit unorm for moderngl's depth textures), so where two surfaces lie
within one depth step the GPU keeps the earlier triangle and this module the nearer one.
llvmpipe's float32 planes also lose precision on slivers, where its weights can be off
by 1e-3; these weights are the accurate ones.  Non-finite inputs draw nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SUBPIXEL_BITS = 8
"""Fractional bits of llvmpipe's fixed-point window positions."""

_ONE = 1 << SUBPIXEL_BITS
_FRAGMENT_BUDGET = 1 << 20
_MAX_POLY = 29
_FAN_SLOTS = 32
_NO_KEY = np.iinfo(np.int64).max

_PLANES = np.array(
    [[-1, 0, 0, 1], [1, 0, 0, 1], [0, -1, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [0, 0, -1, 1]],
    dtype=np.float64,
)


@dataclass
class Coverage:
    """Per-pixel result of rasterizing a triangle list; row 0 is the top of the image.

    ``tri`` (H, W) int64: winning triangle, -1 where nothing was drawn.  ``bary`` (H, W, 3):
    perspective-correct weights of the winner's three original vertices, summing to 1
    (0 where empty).  ``depth`` (H, W): window depth in [0, 1], +inf where empty.
    ``front`` (H, W) bool: the winner is front-facing (CCW in window coordinates).
    """

    tri: np.ndarray
    bary: np.ndarray
    depth: np.ndarray
    front: np.ndarray


def _outcodes(clip: np.ndarray) -> np.ndarray:
    """Bit k set where a float32 vertex is strictly outside clip plane k (draw's cliptest)."""
    x, y, z, w = (clip[..., i] for i in range(4))
    tests = (x > w, x + w < 0, y > w, y + w < 0, z + w < 0, z > w)
    codes = np.zeros(clip.shape[:-1], dtype=np.int64)
    for bit, outside in enumerate(tests):
        codes |= outside.astype(np.int64) << bit
    return codes


@dataclass
class _Polys:
    """Padded convex polygons: float64 and float32 positions, original-vertex weights, clip-made flags."""

    p64: np.ndarray
    p32: np.ndarray
    wts: np.ndarray
    new: np.ndarray
    count: np.ndarray

    @classmethod
    def empty(cls, n: int) -> _Polys:
        """``n`` polygons with no vertices and room for ``_MAX_POLY`` each."""
        return cls(np.zeros((n, _MAX_POLY, 4)), np.zeros((n, _MAX_POLY, 4), dtype=np.float32),
                   np.zeros((n, _MAX_POLY, 3)), np.zeros((n, _MAX_POLY), dtype=bool),
                   np.zeros(n, dtype=np.int64))

    def vertices(self, r: np.ndarray, v: np.ndarray | int) -> tuple[np.ndarray, ...]:
        """Per-vertex arrays at rows ``r`` and slots ``v``."""
        return self.p64[r, v], self.p32[r, v], self.wts[r, v], self.new[r, v]

    def rows(self, r: np.ndarray) -> _Polys:
        """The polygons at rows ``r``."""
        return _Polys(self.p64[r], self.p32[r], self.wts[r], self.new[r], self.count[r])

    def set_rows(self, r: np.ndarray, other: _Polys) -> None:
        """Overwrite rows ``r`` with ``other``."""
        for name in ("p64", "p32", "wts", "new", "count"):
            getattr(self, name)[r] = getattr(other, name)

    def emit(self, r: np.ndarray, values: tuple[np.ndarray, ...]) -> None:
        """Append one vertex to each polygon in ``r``; a polygon that overflows is dropped, as in draw."""
        fits = self.count[r] < _MAX_POLY
        self.count[r[~fits]] = _MAX_POLY + 1
        r, slot = r[fits], self.count[r[fits]]
        for dst, val in zip((self.p64, self.p32, self.wts, self.new), values):
            dst[r, slot] = val[fits]
        self.count[r] += 1


def _clip_plane(polys: _Polys, plane: np.ndarray) -> _Polys:
    """One Sutherland-Hodgman pass in draw's vertex order, with its float32 tests and ``t``.

    The float64 positions and the weights are interpolated with the same ``t`` as the
    float32 positions, so they stay exactly on the original edges.
    """
    count = polys.count
    rows = np.arange(len(count))
    axis = int(np.nonzero(plane[:3])[0][0])
    dist = np.float32(plane[axis]) * polys.p32[..., axis] + polys.p32[..., 3]
    out = _Polys.empty(len(count))
    for i in range(1, int(count.max(initial=0)) + 1):
        active = i <= count
        cur = np.where(i == count, 0, i)
        d_prev = dist[:, i - 1]
        d_cur = dist[rows, cur]
        r = rows[active & (d_prev >= 0)]
        out.emit(r, polys.vertices(r, i - 1))
        r = rows[active & (d_cur * d_prev <= 0) & (d_cur - d_prev != 0)]
        if len(r):
            going_out = d_cur[r] < 0
            o = np.where(going_out, cur[r], i - 1)
            k = np.where(going_out, i - 1, cur[r])
            d_out = dist[r, o]
            t = d_out / (d_out - dist[r, k])
            a64, a32, aw, _ = polys.vertices(r, o)
            b64, b32, bw, _ = polys.vertices(r, k)
            t64 = t.astype(np.float64)[:, None]
            out.emit(r, (a64 + t64 * (b64 - a64), a32 + t[:, None] * (b32 - a32),
                         aw + t64 * (bw - aw), np.ones(len(r), dtype=bool)))
    out.count[(out.count > _MAX_POLY) | ~np.isfinite(dist).all(axis=1)] = 0
    return out


@dataclass
class _Subs:
    """Post-clip triangles of one chunk in draw order: source triangle and per-vertex data."""

    src: np.ndarray
    p64: np.ndarray
    p32: np.ndarray
    wts: np.ndarray
    new: np.ndarray


def _clip_triangles(clip: np.ndarray) -> _Subs:
    """Trivially reject, clip and fan-split one chunk of triangles (draw module semantics)."""
    c32 = clip.astype(np.float32)
    finite = np.isfinite(c32).all(axis=(1, 2))
    codes = _outcodes(c32)
    any_out = codes[:, 0] | codes[:, 1] | codes[:, 2]
    all_out = codes[:, 0] & codes[:, 1] & codes[:, 2]
    inside = np.nonzero(finite & (any_out == 0))[0]
    need = np.nonzero(finite & (any_out != 0) & (all_out == 0))[0]

    src = [inside]
    key = [inside * _FAN_SLOTS]
    parts = [(clip[inside], c32[inside], np.broadcast_to(np.eye(3), (len(inside), 3, 3)),
              np.zeros((len(inside), 3), dtype=bool))]

    if len(need):
        polys = _Polys.empty(len(need))
        polys.p64[:, :3] = clip[need]
        polys.p32[:, :3] = c32[need]
        polys.wts[:, :3] = np.eye(3)
        polys.count[:] = 3
        mask = any_out[need]
        for k, plane in enumerate(_PLANES):
            sel = np.nonzero(((mask >> k) & 1).astype(bool) & (polys.count >= 3))[0]
            if len(sel):
                polys.set_rows(sel, _clip_plane(polys.rows(sel), plane))
        for i in range(2, int(polys.count.max(initial=0))):
            r = np.nonzero(polys.count > i)[0]
            src.append(need[r])
            key.append(need[r] * _FAN_SLOTS + (i - 2))
            parts.append(polys.vertices(r[:, None], np.array([0, i - 1, i])))

    order = np.argsort(np.concatenate(key), kind="stable")
    return _Subs(np.concatenate(src)[order],
                 *(np.concatenate([p[j] for p in parts])[order] for j in range(4)))


def _snap(p32: np.ndarray, new: np.ndarray, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """llvmpipe's float32 viewport transform and 1/256 snap: (X, Y, finite mask).

    Vertices from the vertex shader take draw's JIT path ``fma(x * (1/w), s, t)``; clip-made
    vertices take the C path ``x * (1/w) * s + t``.  Setup then snaps ``(x_w - 0.5) * 256``
    to nearest even.
    """
    one = np.float32(1.0)
    half = np.float32(0.5)
    oow = one / p32[..., 3]
    snapped = []
    for axis, extent in ((0, size[0]), (1, size[1])):
        scale = np.float32(extent * 0.5)
        ndc = p32[..., axis] * oow
        fused = (ndc.astype(np.float64) * float(scale) + float(scale)).astype(np.float32)
        split = ndc * scale + scale
        win = np.where(new, split, fused)
        snapped.append((win - half).astype(np.float64) * _ONE)
    limit = float(1 << 40)
    ok = np.ones(p32.shape[0], dtype=bool)
    for s in snapped:
        ok &= (np.abs(s) < limit).all(axis=1)
    sx, sy = (np.where(ok[:, None], np.rint(s), 0).astype(np.int64) for s in snapped)
    return sx, sy, ok


@dataclass
class _Setup:
    """Culled, CCW-ordered triangles with integer edge equations and float interpolation data."""

    src: np.ndarray
    front: np.ndarray
    edge_a: np.ndarray
    edge_b: np.ndarray
    edge_c: np.ndarray
    box: np.ndarray
    origin: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    inv_area: np.ndarray
    z0: np.ndarray
    dzdx: np.ndarray
    dzdy: np.ndarray
    inv_w: np.ndarray
    weights: np.ndarray


def _setup(subs: _Subs, size: tuple[int, int], cull: str) -> _Setup:
    """Viewport-map, snap, orient, cull and build edge equations (llvmpipe's triangle setup)."""
    width, height = size
    x, y, z, w = (subs.p64[..., i] for i in range(4))
    inv_w = 1.0 / w
    xw = (x * inv_w + 1.0) * (width * 0.5)
    yw = (y * inv_w + 1.0) * (height * 0.5)
    zw = z * inv_w * 0.5 + 0.5
    sx, sy, ok = _snap(subs.p32, subs.new, size)
    ok &= (w > 0).all(axis=1)
    for a in (xw, yw, zw):
        ok &= np.isfinite(a).all(axis=1)
    area = (sx[:, 1] - sx[:, 0]) * (sy[:, 2] - sy[:, 0]) - (sx[:, 2] - sx[:, 0]) * (sy[:, 1] - sy[:, 0])
    ccw = area > 0
    keep = ok & (area != 0)
    if cull == "back":
        keep &= ccw
    elif cull == "front":
        keep &= ~ccw

    idx = np.nonzero(keep)[0]
    order = np.where(ccw[idx, None], [0, 1, 2], [0, 2, 1])
    take = (idx[:, None], order)
    sx, sy = sx[take], sy[take]
    xw, yw, zw, inv_w = xw[take], yw[take], zw[take], inv_w[take]
    weights = subs.wts[idx[:, None], order]

    dx = np.roll(sx, -1, axis=1) - sx
    dy = np.roll(sy, -1, axis=1) - sy
    owned = (dy < 0) | ((dy == 0) & (dx > 0))
    edge_a = -dy * _ONE
    edge_b = dx * _ONE
    edge_c = dy * sx - dx * sy + owned

    box = np.stack(
        [
            np.clip(-((-sx.min(axis=1)) // _ONE), 0, width),
            np.clip(sx.max(axis=1) // _ONE + 1, 0, width),
            np.clip(-((-sy.min(axis=1)) // _ONE), 0, height),
            np.clip(sy.max(axis=1) // _ONE + 1, 0, height),
        ],
        axis=1,
    )

    fx = np.stack([xw, yw], axis=2)
    e1 = fx[:, 1] - fx[:, 0]
    e2 = fx[:, 2] - fx[:, 0]
    farea = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    bad = ~(farea > 0)
    if bad.any():
        snapped = np.stack([sx[bad], sy[bad]], axis=2) / _ONE + 0.5
        fx[bad] = snapped
        e1[bad] = snapped[:, 1] - snapped[:, 0]
        e2[bad] = snapped[:, 2] - snapped[:, 0]
        farea[bad] = e1[bad, 0] * e2[bad, 1] - e1[bad, 1] * e2[bad, 0]

    inv_area = 1.0 / farea
    dz1 = zw[:, 1] - zw[:, 0]
    dz2 = zw[:, 2] - zw[:, 0]
    return _Setup(
        src=subs.src[idx],
        front=ccw[idx],
        edge_a=edge_a,
        edge_b=edge_b,
        edge_c=edge_c,
        box=box,
        origin=fx[:, 0],
        e1=e1,
        e2=e2,
        inv_area=inv_area,
        z0=zw[:, 0],
        dzdx=(e2[:, 1] * dz1 - e1[:, 1] * dz2) * inv_area,
        dzdy=(e1[:, 0] * dz2 - e2[:, 0] * dz1) * inv_area,
        inv_w=inv_w,
        weights=weights,
    )


def _batches(sizes: np.ndarray, budget: int) -> list[slice]:
    """Consecutive slices of ``sizes`` whose sums stay near ``budget`` (a single item may exceed it)."""
    if not len(sizes):
        return []
    group = (np.cumsum(sizes) - sizes) // budget
    bounds = np.nonzero(np.diff(group, prepend=-1, append=group[-1] + 1))[0]
    return [slice(lo, hi) for lo, hi in zip(bounds[:-1], bounds[1:])]


def _spans(st: _Setup, tris: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Exact covered run of every bounding-box row of ``tris``: (triangle, y, x_begin, x_end).

    Each edge ``a*x + k > 0`` with ``k = b*y + c`` bounds x from one side; the integer
    floor divisions make the runs identical to testing every pixel.
    """
    box = st.box[tris]
    rows = np.maximum(box[:, 3] - box[:, 2], 0) * (box[:, 1] > box[:, 0])
    t = np.repeat(tris, rows)
    y = np.arange(rows.sum()) - np.repeat(np.cumsum(rows) - rows, rows) + np.repeat(box[:, 2], rows)
    lo = st.box[t, 0].copy()
    hi = st.box[t, 1].copy()
    for j in range(3):
        a = st.edge_a[t, j]
        k = st.edge_b[t, j] * y + st.edge_c[t, j]
        pos, neg = a > 0, a < 0
        lo[pos] = np.maximum(lo[pos], (-k[pos]) // a[pos] + 1)
        hi[neg] = np.minimum(hi[neg], -((-k[neg]) // -a[neg]))
        hi[(a == 0) & (k <= 0)] = lo[(a == 0) & (k <= 0)]
    live = hi > lo
    return t[live], y[live], lo[live], hi[live]


def _fragments(st: _Setup, t: np.ndarray, y: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixels of a batch of spans: (triangle, flat pixel index, clamped window depth)."""
    n = hi - lo
    start = np.cumsum(n) - n
    step = np.arange(n.sum()) - np.repeat(start, n)
    z0 = (st.z0[t] + st.dzdx[t] * (lo + 0.5 - st.origin[t, 0])
          + st.dzdy[t] * (y + 0.5 - st.origin[t, 1]))
    depth = np.repeat(z0, n) + np.repeat(st.dzdx[t], n) * step
    pix = np.repeat(y * width + lo, n) + step
    return np.repeat(t, n), pix, np.clip(depth, 0.0, 1.0)


def _perspective_weights(st: _Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Perspective-correct weights of the original vertices at pixels (px, py) of triangles ``t``."""
    ox = px + 0.5 - st.origin[t, 0]
    oy = py + 0.5 - st.origin[t, 1]
    e1, e2 = st.e1[t], st.e2[t]
    l1 = (ox * e2[:, 1] - oy * e2[:, 0]) * st.inv_area[t]
    l2 = (oy * e1[:, 0] - ox * e1[:, 1]) * st.inv_area[t]
    lam = np.stack([1.0 - l1 - l2, l1, l2], axis=1)
    q = lam * st.inv_w[t]
    den = q.sum(axis=1)
    bad = ~(den > 0) | ~np.isfinite(den)
    if bad.any():
        clamped = np.clip(lam[bad], 0.0, None) + np.finfo(float).tiny
        q[bad] = clamped * st.inv_w[t[bad]]
        den[bad] = q[bad].sum(axis=1)
    bary = np.einsum("nj,njk->nk", q / den[:, None], st.weights[t])
    return bary / bary.sum(axis=1, keepdims=True)


class _Buffers:
    """Depth-tested framebuffer state in GL's y-up row order, flattened to y * W + x."""

    def __init__(self, width: int, height: int) -> None:
        n = width * height
        self.width = width
        self.depth = np.ones(n)
        self.key = np.full(n, _NO_KEY, dtype=np.int64)
        self.tri = np.full(n, -1, dtype=np.int64)
        self.front = np.zeros(n, dtype=bool)
        self.bary = np.zeros((n, 3))

    def resolve(self, st: _Setup, base: int, t: np.ndarray, pix: np.ndarray, depth: np.ndarray) -> None:
        """Depth test fragments (LESS against the buffer; draw order ``base + t`` breaks ties)."""
        live = depth < 1.0
        t, pix, depth = t[live], pix[live], depth[live]
        if not len(pix):
            return
        best = np.full_like(self.depth, np.inf)
        np.minimum.at(best, pix, depth)
        tied = depth == best[pix]
        best_t = np.full_like(self.key, _NO_KEY)
        np.minimum.at(best_t, pix[tied], t[tied])
        wins = (best < self.depth) | ((best == self.depth) & (best_t < self.key - base))
        sel = tied & (t == best_t[pix]) & wins[pix]
        t, p = t[sel], pix[sel]
        self.depth[p] = depth[sel]
        self.key[p] = t + base
        self.tri[p] = st.src[t]
        self.front[p] = st.front[t]
        self.bary[p] = _perspective_weights(st, t, p % self.width, p // self.width)


def rasterize(clip: np.ndarray, size: tuple[int, int], cull: str = "back", chunk: int = 4096) -> Coverage:
    """Rasterize ``clip`` (T, 3, 4) clip-space triangles in draw order into a ``size`` = (W, H) target.

    ``cull`` is "back", "front" or "none"; ``chunk`` bounds how many triangles are set up
    at once.  Floating-point warnings are silenced inside: overflowing and non-finite
    values are expected from wild inputs and are dropped explicitly.  Returns per-pixel winner, perspective-correct weights of its original
    vertices, window depth and facing, with row 0 at the top of the image.
    """
    clip = np.asarray(clip, dtype=np.float64)
    if clip.ndim != 3 or clip.shape[1:] != (3, 4):
        raise ValueError(f"clip must have shape (T, 3, 4), got {clip.shape}")
    if cull not in ("back", "front", "none"):
        raise ValueError(f"cull must be 'back', 'front' or 'none', got {cull!r}")
    width, height = (int(v) for v in size)
    if width <= 0 or height <= 0:
        raise ValueError(f"size must be positive, got {size}")
    if chunk <= 0:
        raise ValueError(f"chunk must be positive, got {chunk}")

    buf = _Buffers(width, height)
    base = 0
    with np.errstate(all="ignore"):
        for first in range(0, len(clip), chunk):
            subs = _clip_triangles(clip[first:first + chunk])
            subs.src += first
            st = _setup(subs, (width, height), cull)
            rows = np.maximum(st.box[:, 3] - st.box[:, 2], 0)
            for group in _batches(rows, _FRAGMENT_BUDGET):
                t, y, lo, hi = _spans(st, np.arange(len(rows))[group])
                for part in _batches(hi - lo, _FRAGMENT_BUDGET):
                    buf.resolve(st, base, *_fragments(st, t[part], y[part], lo[part], hi[part], width))
            base += len(st.src)

    def image(a: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(a.reshape((height, width) + a.shape[1:])[::-1])

    drawn = buf.tri >= 0
    return Coverage(
        tri=image(buf.tri),
        bary=image(buf.bary),
        depth=image(np.where(drawn, buf.depth, np.inf)),
        front=image(buf.front),
    )
