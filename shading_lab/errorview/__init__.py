"""The error view: where, and by how much, a shading mode misses the exact surface (or Phong, or the reference).

`errormap.error_map(renderer, draw_list, target)` measures one draw list (headless or on a window's context);
`exact.ExactSurfaces` draws the exact surfaces on the GPU; `live.LiveErrorView` keeps the whole map on the GPU
for a view at the frame rate; `heatmap` turns maps into pictures (`commands/render_error.py` is `render --error`).
Only the names below live here, so the CLI can declare its arguments without GL or NumPy.
"""

TARGETS: tuple[str, ...] = ("truth", "phong", "reference")
"""What a mode is measured against: the exact surface, per-pixel Phong on the same mesh, the float64 reference."""
DEFAULT_SCALE = 32.0
"""|Δ| (8-bit levels) at the top of the colour bar unless --error-scale says otherwise; larger errors saturate."""
