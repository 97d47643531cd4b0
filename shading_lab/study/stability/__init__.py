"""The numerical stability study: stiff and extreme cases, each GPU image (float32) held to the NumPy
reference (float64) within the float32 bound of `shading_lab.numerics` (docs/numerics.md).

- `catalogue`: the cases (scenes/extreme/*.toml and the generated meshes of `mesh_cases`), with their notes;
- `eps`: eps, the relative float32 error of s, measured by the GLSL probe (shaders/pow_probe.*) and in renders;
- `evaluate`: one case in one mode and specular variant against the reference and its bound;
- `report`: tables, summary, JSON and contact sheets.

`shading-lab study stability` is `commands/study_stability.py`, the only part that prints.
"""
