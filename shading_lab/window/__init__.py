"""The interactive window (`shading-lab view`): glfw loop, key table, camera controls, file watching, overlays, and
the optional Dear ImGui layer (control panel, HUD, comparison labels, light markers).

`app`, `glfw_window`, `live`, `saving`, `overlay`, `gui`, `controls` and `imgui_gl` touch glfw, GL or ImGui; `session`, `keys`,
`state`, `camera`, `hud`, `panels`, `watch` and `screenshot` are plain Python, so what each key and control does
can be tested without a display.
"""
