"""The lecture's figures drawn from the lab's own numbers: scanline profiles, BRDF lobes and turntables.

Each module computes its data with the renderers or the NumPy lighting function (tested against them)
and draws it; matplotlib, where needed, is imported only in `mpl`.
"""
