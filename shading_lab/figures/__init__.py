"""The lecture's figures drawn from the lab's own numbers: sweeps, scanline profiles, BRDF lobes and turntables,
the labels of mode sheets (`labels`), and the gallery of lecture scenes that names the command of each (`gallery`).

Each module computes its data with the renderers or the NumPy lighting function (tested against them)
and draws it; matplotlib, where needed, is imported only in `mpl`.
"""
