"""Analytic specs (parse_spec) and the surface factory (load_surface)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from graspqp import (
    Box,
    Cylinder,
    Ellipsoid,
    GraspQPWarning,
    InvalidInputError,
    MeshError,
    OffsetSurface,
    Sphere,
    UnknownNameError,
    load_surface,
    parse_spec,
)

RHO = 0.01


def test_parse_spec_kinds():
    sphere = parse_spec("sphere:0.05", fingertip_radius=0.01)
    assert isinstance(sphere, Sphere) and sphere.radius == 0.05 and sphere.fingertip_radius == 0.01
    ellipsoid = parse_spec(" Ellipsoid: 0.03, 0.06 ,0.09 ")
    assert isinstance(ellipsoid, Ellipsoid)
    np.testing.assert_array_equal(ellipsoid.semi_axes, [0.03, 0.06, 0.09])
    box = parse_spec("box:0.1,0.2,0.3", fingertip_radius=RHO)
    assert isinstance(box, Box)
    np.testing.assert_array_equal(box.extents, [0.1, 0.2, 0.3])
    cylinder = parse_spec("cylinder:0.05,0.2", fingertip_radius=RHO)
    assert isinstance(cylinder, Cylinder) and (cylinder.radius, cylinder.height) == (0.05, 0.2)


def test_parse_spec_rounded_ellipsoid_is_offset_mesh():
    surface = parse_spec("ellipsoid:0.03,0.06,0.09", fingertip_radius=RHO)
    assert isinstance(surface, OffsetSurface) and surface.is_convex
    np.testing.assert_allclose(surface.bounds[1], [0.04, 0.07, 0.10], atol=1e-9)


@pytest.mark.parametrize(
    ("spec", "error", "message"),
    [
        ("sphere", InvalidInputError, "kind:numbers"),
        ("sphere:", InvalidInputError, "needs 1 number"),
        ("sphere:abc", InvalidInputError, "must be numbers"),
        ("sphere:1,2", InvalidInputError, "needs 1 number"),
        ("box:1,2", InvalidInputError, "needs 3 numbers"),
        ("cylinder:0.05", InvalidInputError, "needs 2 numbers"),
        ("ellipsoid:1,2,3,4", InvalidInputError, "needs 3 numbers"),
        ("sphere:-1", InvalidInputError, "> 0"),
        ("sphere:0", InvalidInputError, "> 0"),
        ("ellipsoid:1,nan,3", InvalidInputError, "finite"),
        ("cube:1", UnknownNameError, "sphere, ellipsoid, box, cylinder"),
        ("box:0.1,0.1,0.1", InvalidInputError, "fingertip_radius"),  # sharp edges need rho > 0
    ],
)
def test_parse_spec_errors(spec, error, message):
    with pytest.raises(error, match=message):
        parse_spec(spec)


def test_parse_spec_not_a_string():
    with pytest.raises(InvalidInputError):
        parse_spec(3.0)  # type: ignore[arg-type]


def test_load_surface_accepts_everything(tmp_path):
    sphere = Sphere(0.05)
    assert load_surface(sphere, RHO) is sphere
    assert isinstance(load_surface("sphere:0.05", RHO), Sphere)
    assert isinstance(load_surface(trimesh.creation.box(extents=[0.1] * 3), RHO), OffsetSurface)
    path = tmp_path / "box.ply"
    trimesh.creation.box(extents=[0.1] * 3).export(path)
    for value in (path, str(path)):
        surface = load_surface(value, RHO)
        assert isinstance(surface, OffsetSurface) and surface.fingertip_radius == RHO
    towel = load_surface("towel_roll", RHO)
    assert isinstance(towel, OffsetSurface) and towel.is_convex


def test_load_surface_repairs_with_warning(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=2)
    path = tmp_path / "inside_out.obj"
    trimesh.Trimesh(sphere.vertices, sphere.faces[:, ::-1], process=False).export(path)
    with pytest.warns(GraspQPWarning, match="repaired"):
        surface = load_surface(path, RHO)
    assert surface.query([0.0, 0.0, 2.0]).distance[0] > 0


def test_load_surface_errors(tmp_path):
    with pytest.raises(MeshError, match="not found"):
        load_surface(tmp_path / "missing.stl", RHO)
    with pytest.raises(MeshError, match="not found"):
        load_surface("no_such_bundled_object", RHO)
    with pytest.raises(UnknownNameError, match="sphre"):
        load_surface("sphre:0.05", RHO)
    with pytest.raises(InvalidInputError, match="rounded fingertip"):
        load_surface("towel_roll", 0.0)
    with pytest.raises(InvalidInputError, match="rounded fingertip"):
        load_surface(trimesh.creation.box(), float("nan"))
    with pytest.raises(InvalidInputError, match="cannot make a surface"):
        load_surface(42, RHO)
