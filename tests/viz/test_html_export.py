"""The standalone HTML export and the meshcat scene (no browser needed; see test_browser.py)."""
from __future__ import annotations

import base64
import re

import meshcat
import numpy as np
import pytest
import umsgpack

import sfplanner as sf
from sfplanner.viz import export_html, show
from sfplanner.viz.recording import RecordingWindow, recording_to_html

from tests.viz.viz_standins import (FiveBar, SinusoidAtlas, five_bar_result, standin_sinusoid, standin_sinusoid_result,
                                    write_tetra_stl)

_B64_COMMAND = re.compile(r'^"([A-Za-z0-9+/=]{8,})",?$', re.M)


def page_commands(page: str) -> list[dict]:
    """Decode the recorded meshcat commands embedded in an exported page."""
    return [umsgpack.unpackb(base64.b64decode(m)) for m in _B64_COMMAND.findall(page)]


def external_urls(page: str) -> list[str]:
    """src/href attributes (and CSS url(), @import) pointing at the network."""
    pat = re.compile(
        r"""(?:src|href)\s*=\s*["']?\s*((?:https?:)?//[^"' >]+)|url\(\s*["']?((?:https?:)?//[^)"']+)|@import\s+["']((?:https?:)?//[^"']+)""",  # noqa: E501
        re.I)
    return [next(g for g in m.groups() if g) for m in pat.finditer(page)]


def test_external_url_detector_can_fail():
    assert external_urls('<script src="https://cdn.example/x.js"></script>') == ["https://cdn.example/x.js"]
    assert external_urls("<link rel=stylesheet href=//cdn.example/a.css>") == ["//cdn.example/a.css"]
    assert external_urls("<style>@import 'http://x/y.css';</style>") == ["http://x/y.css"]
    assert external_urls('<script>var s = "http://www.w3.org/2000/svg";</script>') == []


def test_five_bar_page_is_self_contained_and_animated(tmp_path):
    mech, res = FiveBar(), five_bar_result(n=40)
    out = tmp_path / "path.html"
    info = export_html(mech, res, out)
    page = out.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>")
    assert external_urls(page) == []
    assert "<script src" not in page and "<link" not in page  # the viewer is inlined
    assert "MeshCat" in page and len(page) > 500_000  # meshcat's bundle (three.js) is in the page
    cmds = page_commands(page)
    kinds = [c["type"] for c in cmds]
    assert kinds.count("set_object") == len(info.objects) == 4 * 3 + 2 + 2 + 2  # bodies, 2 pivots, trace, marker, floor, axes
    anims = [c for c in cmds if c["type"] == "set_animation"]
    assert len(anims) == 1
    clips = {a["path"]: a["clip"] for a in anims[0]["animations"]}
    bodies = [f"/meshcat/sfplanner/mechanism/bodies/{n}" for n in ("01_a1", "02_b1", "03_a2", "04_b2")]
    assert set(bodies) <= set(clips)
    assert anims[0]["options"]["repetitions"] == float("inf")
    # One keyframe per path point; the body 01_a1 (first actuator) rotates about z by a1.
    track = {t["name"]: t for t in clips[bodies[0]]["tracks"]}[".quaternion"]
    assert len(track["keys"]) == len(res.path)
    x, y, z, w = track["keys"][-1]["value"]
    assert np.isclose(2 * np.arctan2(z, w), res.path[-1, 0], atol=1e-6)
    assert info.duration > 0 and info.frame == "platform"
    # the trace of the platform is a line through the platform positions
    trace = next(c for c in cmds if c["type"] == "set_object" and c["path"].endswith("/mechanism/trace"))
    assert trace["object"]["object"]["type"] == "Line"
    pos = np.frombuffer(trace["object"]["geometries"][0]["data"]["attributes"]["position"]["array"].data,
                        dtype=np.float32).reshape(-1, 3)
    assert len(pos) == len(res.path)
    p_end = mech.frame_positions(res.path[-1])["platform"]
    np.testing.assert_allclose(pos[-1], p_end, atol=1e-5)


def test_visual_model_meshes_are_inlined(tmp_path):
    stl = write_tetra_stl(tmp_path / "tetra.stl")
    mech = FiveBar(visuals=True, mesh_file=str(stl))
    out = tmp_path / "vis.html"
    info = export_html(mech, five_bar_result(n=10), out, frame="tip2")
    page = out.read_text(encoding="utf-8")
    assert str(stl) not in page and external_urls(page) == []
    objs = [c for c in page_commands(page) if c["type"] == "set_object"]
    geoms = [g for c in objs for g in c["object"].get("geometries", [])]
    assert any(g["type"] == "_meshfile" and g["format"] == "stl" for g in geoms)
    assert sum(g["type"] == "CylinderGeometry" for g in geoms) >= 3  # URDF cylinders
    assert any(g["type"] == "BoxGeometry" for g in geoms)  # the base plate
    assert info.frame == "tip2"
    assert not any(p.endswith("/link0") for p in info.objects)  # no stick figure when visuals exist


def test_implicit_mechanism_path_and_atlas_view(tmp_path):
    atlas = SinusoidAtlas()
    res = standin_sinusoid_result(atlas)
    out = tmp_path / "sin.html"
    info = export_html(standin_sinusoid(), res, out, coords=("q1", "q2", "q0"))
    cmds = page_commands(out.read_text(encoding="utf-8"))
    paths = {c["path"] for c in cmds if c["type"] == "set_object"}
    assert {"/meshcat/sfplanner/coordinates/curve", "/meshcat/sfplanner/coordinates/marker",
            "/meshcat/sfplanner/coordinates/atlas"} <= paths
    pts = next(c for c in cmds if c["path"] == "/meshcat/sfplanner/coordinates/atlas")
    attrs = pts["object"]["geometries"][0]["data"]["attributes"]
    assert "color" in attrs  # colored by b
    n = len(attrs["position"]["array"].data) // 12
    assert n == len(atlas.centers)
    assert info.coords == ("q1", "q2", "q0") and info.atlas_coords == ("q1", "q2", "q0")
    assert "/meshcat/sfplanner/coordinates/marker" in info.animated


def test_atlas_centers_beside_a_mechanism(tmp_path):
    res = five_bar_result(n=20)
    atlas = SinusoidAtlas()
    atlas.coordinate_names = ("a1", "b1", "b")  # reuse its numbers as an (a1, b1, b) atlas
    atlas.centers = atlas.centers[:, 1:]
    info = export_html(FiveBar(), res, tmp_path / "fb.html", atlas=atlas, atlas_coords=("a1", "b1", "b"))
    assert "/meshcat/sfplanner/atlas_view/atlas" in info.objects
    assert "/meshcat/sfplanner/atlas_view/marker" in info.animated
    assert "a1, b1, b" in info.caption()


def test_bad_arguments_are_query_errors(tmp_path):
    with pytest.raises(sf.QueryError, match="unknown frame 'nope'"):
        export_html(FiveBar(), five_bar_result(n=5), tmp_path / "x.html", frame="nope")
    with pytest.raises(sf.QueryError, match="unknown coordinate 'zz'"):
        export_html(standin_sinusoid(), standin_sinusoid_result(), tmp_path / "x.html", coords=("q0", "q1", "zz"))
    with pytest.raises(sf.QueryError, match="three coordinates"):
        export_html(standin_sinusoid(), standin_sinusoid_result(), tmp_path / "x.html", coords=("q0", "q1"))
    with pytest.raises(sf.QueryError, match="no atlas"):
        export_html(FiveBar(), five_bar_result(n=5), tmp_path / "x.html", atlas_coords=("a1", "b1", "b"))


def test_recording_window_replays_in_order():
    win = RecordingWindow()
    vis = meshcat.Visualizer(window=win)
    vis["a/b"].set_transform(np.eye(4))
    vis["a"].delete()
    assert [k for k, _, _ in win.commands] == ["set_transform", "delete"]
    assert win.paths() == ["/meshcat/a/b", "/meshcat/a"]
    page = recording_to_html(win, title="t<1>")
    assert "<title>t&lt;1&gt;</title>" in page
    assert [c["type"] for c in page_commands(page)] == ["set_transform", "delete"]


def test_show_draws_into_a_given_visualizer(capsys):
    win = RecordingWindow()
    vis = show(FiveBar(), five_bar_result(n=8), vis=meshcat.Visualizer(window=win))
    assert "set_animation" in [k for k, _, _ in win.commands]
    assert vis.window is win


def test_show_starts_a_live_server_and_prints_its_url(capsys):
    vis = show(FiveBar(), five_bar_result(n=8))
    try:
        out = capsys.readouterr().out
        assert re.search(r"sfplanner: meshcat viewer at http://127\.0\.0\.1:\d+/static/", out)
    finally:
        proc = vis.window.server_proc
        proc.kill()
        proc.wait(timeout=10)


def test_real_sinusoid_plan_exports_path_over_coordinates(sinusoid_result, tmp_path):
    """The engine's plan of the paper's sinusoid query, on an ImplicitMechanism (no Pinocchio)."""
    from tests.implicit_models import make_sinusoid

    res = sinusoid_result
    info = export_html(make_sinusoid(), res, tmp_path / "fig8.html", coords=("q2", "q3", "q1"))
    cmds = page_commands((tmp_path / "fig8.html").read_text(encoding="utf-8"))
    by_path = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    pts = by_path["/meshcat/sfplanner/coordinates/atlas"]["object"]["geometries"][0]["data"]["attributes"]
    assert len(pts["position"]["array"].data) // 12 == res.n_charts
    curve = by_path["/meshcat/sfplanner/coordinates/curve"]["object"]["geometries"][0]["data"]["attributes"]
    assert len(curve["position"]["array"].data) // 12 == len(res.path)
    assert info.ranges["q2"][0] <= -4.3 and info.ranges["q2"][1] >= 4.3


def test_shipped_five_bar_uses_its_urdf_visuals(fivebar_plan, tmp_path):
    mech, res = fivebar_plan
    info = export_html(mech, res, tmp_path / "fb.html")
    n_vis = len(mech.visual_model.geometryObjects)
    assert len(info.objects) == n_vis + 4  # the URDF's cylinders, trace, marker, floor, axes
    assert len(info.animated) == mech.pin_model.njoints - 1 + 1  # every body and the marker
    assert info.frame.startswith("leg1_tip")
    cmds = page_commands((tmp_path / "fb.html").read_text(encoding="utf-8"))
    anim = next(c for c in cmds if c["type"] == "set_animation")
    tracks = anim["animations"][0]["clip"]["tracks"]
    assert len(tracks[0]["keys"]) == len(res.path)


def test_no_path_result_shows_the_mechanism_at_home(fivebar_plan, tmp_path):
    import dataclasses

    mech, res = fivebar_plan
    empty = dataclasses.replace(res, status="no_path", path=np.zeros((0, mech.nq)), b=np.zeros(0),
                                message="no path: exhausted")
    with pytest.warns(UserWarning, match="no path"):
        info = export_html(mech, empty, tmp_path / "none.html")
    cmds = page_commands((tmp_path / "none.html").read_text(encoding="utf-8"))
    assert "set_animation" not in [c["type"] for c in cmds] and info.duration == 0
    assert any(p.endswith("/mechanism/marker") for p in info.objects)
    with pytest.raises(sf.QueryError, match="nothing to show"):
        export_html(mech, None, tmp_path / "x.html")
