"""The composed GLSL kept between processes (`glsl_cache`): a kept program is exactly the one composition makes, an
edited file is composed afresh, and a broken, foreign or unwritable cache only costs the time it would have saved."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from shading_lab import glsl_cache, shader_source
from shading_lab.draw_list import prepare
from shading_lab.features import Features
from shading_lab.modes import names as mode_names
from shading_lab.paths import CACHE_ENV, SCENE_DIR, SHADER_DIR
from shading_lab.scene import load_scene
from shading_lab.shader_source import MAX_SHADER_BYTES, compose, program_sources

ROOT = Path(__file__).resolve().parents[1]
PHONG = {"vertex": "phong.vert", "fragment": "phong.frag"}


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache" / "glsl"


def _programs() -> list[tuple[str, Features]]:
    found = []
    for name in ("default.toml", "teapot.toml", "spotlight.toml", "torus.toml"):
        scene = load_scene(SCENE_DIR / name)
        for mode in mode_names():
            found.append((mode, prepare(scene, mode=mode, size=(8, 6)).features))
    return found


def _composed(mode: str, features: Features) -> dict:
    """The program as composition makes it, the cache left out of it."""
    entry = shader_source.mode_entry(mode)
    defines = shader_source.mode_features(mode, features).defines()
    return {stage: compose(SHADER_DIR / name, defines, (SHADER_DIR,)) for stage, name in entry.stages.items()}


def test_a_kept_program_is_the_one_composition_makes(cache, monkeypatch) -> None:
    """Every mode of four shipped scenes: the first call keeps its program, and a second one, with composition
    made to fail, gives the same text and the same files."""
    programs = _programs()
    expected = [_composed(mode, features) for mode, features in programs]
    for mode, features in programs:
        program_sources(mode, features)
    assert len(list(cache.glob("*.json"))) >= 4

    def refuse(*args, **kwargs):
        raise AssertionError("composed again although the program was kept")

    monkeypatch.setattr(shader_source, "compose", refuse)
    for (mode, features), want in zip(programs, expected):
        got = program_sources(mode, features)
        assert {stage: (s.text, s.files) for stage, s in got.items()} == want


def test_an_edited_file_is_composed_afresh(cache, tmp_path) -> None:
    """An entry holds the text of every file it was made from: one changed character in an include (or the file
    gone) and it is not used; the old text back, and it is."""
    folder = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, folder)
    defines = Features().defines()
    read: dict[str, dict[Path, str]] = {stage: {} for stage in PHONG}
    stages = {stage: compose(folder / name, defines, (folder,), read[stage]) for stage, name in PHONG.items()}
    glsl_cache.store(PHONG, folder, defines, stages, read)
    assert glsl_cache.load(PHONG, folder, defines, MAX_SHADER_BYTES) == stages
    lighting = folder / "lighting.glsl"
    original = lighting.read_text()
    lighting.write_text(original.replace("max(", "max (", 1))
    assert glsl_cache.load(PHONG, folder, defines, MAX_SHADER_BYTES) is None
    lighting.unlink()
    assert glsl_cache.load(PHONG, folder, defines, MAX_SHADER_BYTES) is None
    lighting.write_text(original)
    assert glsl_cache.load(PHONG, folder, defines, MAX_SHADER_BYTES) == stages
    other = {**defines, next(iter(defines)): 1 - int(next(iter(defines.values())))}
    assert glsl_cache.load(PHONG, folder, other, MAX_SHADER_BYTES) is None


def test_a_program_with_a_file_in_a_nested_folder_is_not_kept(cache, tmp_path) -> None:
    """In a nested folder an include could later resolve to a new file beside the including one, which the
    entry's files would not show: such programs are never kept."""
    folder = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, folder)
    (folder / "more").mkdir()
    shutil.move(folder / "blocks.glsl", folder / "more" / "blocks.glsl")
    for name in ("phong.vert", "phong.frag", "lighting.glsl"):
        path = folder / name
        path.write_text(path.read_text().replace('#include "blocks.glsl"', '#include "more/blocks.glsl"'))
    defines = Features().defines()
    read: dict[str, dict[Path, str]] = {stage: {} for stage in PHONG}
    stages = {stage: compose(folder / name, defines, (folder,), read[stage]) for stage, name in PHONG.items()}
    assert any(path.parent.name == "more" for _, used in stages.values() for path in used)
    glsl_cache.store(PHONG, folder, defines, stages, read)
    assert not cache.exists() or not list(cache.glob("*.json"))


@pytest.mark.parametrize("broken", ["garbage", "wrong types", "other key", "too few stages", "no files", "folder",
                                    "fifo"])
def test_a_broken_entry_is_passed_over(cache, broken: str) -> None:
    """Whatever lies where a program's entry should be, the program is composed as without a cache (and the
    entry made again where it can be)."""
    mode, features = "phong", Features()
    want = _composed(mode, features)
    program_sources(mode, features)
    (entry,) = cache.glob("*.json")
    data = json.loads(entry.read_text())
    entry.unlink()
    if broken == "garbage":
        entry.write_bytes(b"\x00{not json")
    elif broken == "wrong types":
        data["stages"]["fragment"] = [17, ["x"]]
        entry.write_text(json.dumps(data))
    elif broken == "other key":
        data["key"] = data["key"].replace("phong", "flat")
        entry.write_text(json.dumps(data))
    elif broken == "too few stages":
        del data["stages"]["vertex"]
        entry.write_text(json.dumps(data))
    elif broken == "no files":
        data["sources"], data["stages"]["fragment"][1] = {}, []
        data["stages"]["vertex"][1] = []
        entry.write_text(json.dumps(data))
    elif broken == "folder":
        entry.mkdir()
    else:
        os.mkfifo(entry)
    got = program_sources(mode, features)
    assert {stage: (s.text, s.files) for stage, s in got.items()} == want


def test_a_cache_folder_that_cannot_be_made_costs_nothing_but_time(tmp_path, monkeypatch) -> None:
    blocker = tmp_path / "a file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(CACHE_ENV, str(blocker))
    want = _composed("gouraud", Features())
    got = program_sources("gouraud", Features())
    assert {stage: (s.text, s.files) for stage, s in got.items()} == want
    assert blocker.read_text() == "not a folder"


def test_entries_beyond_the_limit_go_oldest_first(cache, monkeypatch) -> None:
    monkeypatch.setattr(glsl_cache, "MAX_ENTRIES", 3)
    names: list[str] = []
    for mode, features in _programs():
        entry = shader_source.mode_entry(mode)
        key = glsl_cache._key(dict(entry.stages), SHADER_DIR, shader_source.mode_features(mode, features).defines())
        name = glsl_cache._entry(key, cache).name
        if name not in names and len(names) < 6:
            program_sources(mode, features)
            names.append(name)
    assert len(names) == 6
    assert sorted(p.name for p in cache.glob("*.json")) == sorted(names[-3:])


def test_a_file_changed_between_two_stages_is_not_kept(cache, tmp_path, monkeypatch) -> None:
    """An include both stages read, saved anew after the vertex stage read it: the program is composed as it
    was read, but not kept, so no entry pairs a stage with text it was not made from."""
    folder = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, folder)
    monkeypatch.setattr(shader_source, "_SHIPPED", folder.resolve())
    real = shader_source.compose

    def compose_then_save(path, *args):
        out = real(path, *args)
        if path.name == "phong.vert":
            blocks = folder / "blocks.glsl"
            blocks.write_text(blocks.read_text() + "\n// saved again\n")
        return out

    monkeypatch.setattr(shader_source, "compose", compose_then_save)
    shader_source.stage_sources(PHONG, folder)
    assert not cache.exists() or not list(cache.glob("*.json"))
    monkeypatch.setattr(shader_source, "compose", real)
    shader_source.stage_sources(PHONG, folder)
    assert len(list(cache.glob("*.json"))) == 1


def test_a_folder_with_a_symlink_is_not_kept_and_an_entry_is_never_written_through_one(cache, tmp_path,
                                                                                       monkeypatch) -> None:
    """An entry names the files a link led to, and the link can be pointed elsewhere: a folder holding one is
    not kept. A link planted where an entry goes is replaced, and the file it pointed to stays as it was."""
    folder = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, folder)
    (folder / "other.glsl").symlink_to(folder / "lighting.glsl")
    monkeypatch.setattr(shader_source, "_SHIPPED", folder.resolve())
    shader_source.stage_sources(PHONG, folder)
    assert not cache.exists() or not list(cache.glob("*.json"))
    (folder / "other.glsl").unlink()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    defines = Features().defines()
    key = glsl_cache._key(PHONG, folder, defines)
    cache.mkdir(parents=True, exist_ok=True)
    glsl_cache._entry(key, cache).symlink_to(victim)
    shader_source.stage_sources(PHONG, folder, defines)
    assert victim.read_text() == "keep me"
    assert not glsl_cache._entry(key, cache).is_symlink()
    assert glsl_cache.load(PHONG, folder, defines, MAX_SHADER_BYTES) is not None


def test_no_home_folder_costs_only_the_composition(monkeypatch) -> None:
    """With no $SHADING_LAB_CACHE, no $XDG_CACHE_HOME and no home folder to find (Path.home raises), the program
    is composed and nothing escapes."""
    for name in (CACHE_ENV, "XDG_CACHE_HOME"):
        monkeypatch.delenv(name, raising=False)

    def no_home() -> Path:
        raise RuntimeError("Could not determine home directory.")

    monkeypatch.setattr(Path, "home", staticmethod(no_home))
    want = _composed("flat", Features())
    got = program_sources("flat", Features())
    assert {stage: (s.text, s.files) for stage, s in got.items()} == want


def test_a_render_with_its_program_kept_does_not_load_the_composer(cache, tmp_path) -> None:
    """What the cache is for: the second cold `render` of a scene reads its program and leaves the preprocessor
    and the pruner unimported (their imports and the composition are 8-10 ms of a cold start)."""
    script = ("import sys\nfrom shading_lab import cli\n"
              f"code = cli.main(['render', {str(SCENE_DIR / 'default.toml')!r}, '--size', '32x24', '-o', sys.argv[1]])\n"
              "print(code, 'shading_lab.glsl_preprocess' in sys.modules, 'shading_lab.glsl_prune' in sys.modules)\n")
    env = {**os.environ, CACHE_ENV: str(cache.parent)}
    runs = [subprocess.run([sys.executable, "-c", script, str(tmp_path / f"{i}.png")], env=env, cwd=ROOT,
                           capture_output=True, text=True, timeout=120, check=False) for i in range(2)]
    assert [r.stdout.split()[-3:] for r in runs] == [["0", "True", "True"], ["0", "False", "False"]], \
        [r.stderr for r in runs]
    assert (tmp_path / "0.png").read_bytes() == (tmp_path / "1.png").read_bytes()
