"""The turbine file: values of Tables A1/A2, and every validation error with its message."""
import argparse
import math
import re
import tempfile
from pathlib import Path

import numpy as np
import pytest

from wecs_ocp import load_turbine
from wecs_ocp.errors import ParameterError
from wecs_ocp.parameters import DEFAULT_TURBINE, shipped_turbines, with_changes

SHIPPED = Path(__file__).resolve().parents[1] / "wecs_ocp" / "data" / DEFAULT_TURBINE


def test_paper_values(turbine):
    b, t, g = turbine.blade, turbine.tower, turbine.gearbox
    assert np.allclose(b.mass, [928, 560, 207])
    assert np.allclose(b.section_radius, [3.9, 11.7, 19.5])
    assert np.allclose(np.degrees(b.twist), [7.65, 4.53, 2.72])
    assert np.allclose(t.mass, [56.214e3, 38.581e3, 23.901e3])
    assert (g.z_sun, g.z_planet, g.z_ring) == (21, 39, 99)
    assert g.ratio == pytest.approx(60.0, rel=1e-12)
    assert turbine.generator.pole_pairs == 1
    assert turbine.rotor_radius == pytest.approx(23.4)
    assert any(a.startswith("tower.E") for a in turbine.assumptions)


def write(tmp_path, text):
    p = tmp_path / "t.toml"
    p.write_text(text)
    return p


def edited(pattern, repl, count=1):
    text = SHIPPED.read_text()
    new, n = re.subn(pattern, repl, text, count=count, flags=re.M)
    assert n == count, pattern
    return new


@pytest.mark.parametrize("pattern, repl, expect", [
    (r"^inertia = \{ value = 5000\.0.*$\n", "", r"\[hub.inertia\] missing key"),
    (r"^rated_power = ", "rated_powr = ", r"\[turbine.rated_powr\] unknown key. Did you mean 'rated_power'\?"),
    (r'value = \[928\.0, 560\.0, 207\.0\]', 'value = "heavy"', r"\[blade.mass\] expected a non-empty list"),
    (r'mass = \{ value = \[928\.0, 560\.0, 207\.0\], unit = "kg"', 'mass = { value = [928.0, "x", 207.0], unit = "kg"',
     r"\[blade.mass\] expected a number, got 'x'"),
    (r'E = \{ value = 2\.1e11, unit = "N/m\^2"', 'E = { value = 2.1e11, unit = "psi"',
     r"\[tower.E\] unit 'psi' is not accepted; expected one of \['N/m\^2'\]"),
    (r"value = \[928\.0, 560\.0, 207\.0\]", "value = [928.0, nan, 207.0]", r"\[blade.mass\] expected a finite number"),
    (r"value = \[928\.0, 560\.0, 207\.0\]", "value = [928.0, -560.0, 207.0]", r"\[blade.mass\] expected a positive value"),
    (r"K_ms = \{ value = 3\.67e7", "K_ms = { value = 0.0", r"\[shafts.K_ms\] expected a positive value"),
    (r"length = \{ value = \[22\.33, 22\.33, 22\.33\]", "length = { value = [22.33, inf, 22.33]",
     r"\[tower.length\] expected a finite number"),
    (r"^inertia = \{ value = 5000\.0", "inertia = { value = -5000.0", r"\[hub.inertia\] expected a positive value"),
    (r"D_ms = \{ value = 200\.0", "D_ms = { value = -1.0", r"\[shafts.D_ms\] expected a value >= 0"),
    (r"chord = \{ value = \[1\.56, 1\.459, 0\.8315\]", "chord = { value = [1.56, 1.459]",
     r"\[blade.chord\] has 2 entries but blade.E has 3; section arrays must have equal length"),
    (r"z_ring = \{ value = 99", "z_ring = { value = 100",
     r"\[gearbox.z_ring\] ring teeth 100 != sun \+ 2 planet = 21 \+ 2\*39 = 99"),
    (r"z_sun = \{ value = 21", "z_sun = { value = 21.5", r"\[gearbox.z_sun\] expected a whole number"),
    (r"^n_blades = \{ value = 3, unit = \"-\"", 'n_blades = { value = 3, unit = "-", colour = "red"',
     r"\[turbine.n_blades\] unknown field 'colour'"),
    (r'^(air_density = \{ value = 1\.225, unit = "kg/m\^3"), source = "Table A1 \(rho\)" \}', r"\1 }",
     r"\[environment.air_density\] missing 'source'"),
    (r'I_flap = \{ value = \[7\.7e-5, 5e-4', 'I_flap = { value = [7.7e-5, 1e308',
     r"\[blade.E, I_flap\] blade.EI_flap = E \* I_flap overflows at section 1"),
    (r'^I = \{ value = \[1\.474, 0\.414', 'I = { value = [1.474, 1e308',
     r"\[tower.E, I\] tower.EI_fa = E \* I overflows at section 1"),
    (r'^principal_axes = "rotor-plane"', 'principal_axes = "otor-plane"',
     r"blade.principal_axes: 'otor-plane' is not a frame of the bending stiffness"),
])
def test_validation_messages(tmp_path, pattern, repl, expect):
    path = write(tmp_path, edited(pattern, repl))
    with pytest.raises(ParameterError, match=expect) as info:
        load_turbine(path)
    assert str(path) in str(info.value)


def test_missing_table_and_bad_toml(tmp_path):
    with pytest.raises(ParameterError, match=r"\[pitch\] missing table"):
        load_turbine(write(tmp_path, SHIPPED.read_text().split("[pitch]")[0]))
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_turbine(write(tmp_path, "schema = 1\n[blade\n"))
    with pytest.raises(ParameterError, match="cannot read the turbine file"):
        load_turbine(tmp_path / "absent.toml")


def test_degrees_are_converted(turbine):
    assert turbine.pitch.pitch_max == pytest.approx(math.pi / 2)
    assert turbine.gearbox.pressure_angle == pytest.approx(math.radians(20))


@pytest.mark.parametrize("changes, expect", [
    ({"tower": {"E": -1.0}}, r"\[tower.E\] expected a positive value, got -1.0"),
    ({"tower": {"damping": np.array([0.01, -0.01, 0.01])}}, r"\[tower.damping\] expected a value >= 0, got -0.01"),
    ({"tower": {"mass": [1.0, 2.0]}}, r"\[tower.mass\] has 2 entries but tower.I has 3"),
    ({"blade": {"chord": [1.0, math.nan, 1.0]}}, r"\[blade.chord\] expected a finite number, got nan"),
    ({"gearbox": {"z_sun": 21.5}}, r"\[gearbox.z_sun\] expected a whole number"),
    ({"gearbox": {"z_ring": 100}}, r"\[gearbox.z_ring\] ring teeth 100 != sun \+ 2 planet"),
    ({"pitch": {"pitch_min": 2.0}}, r"\[pitch.pitch_min\] must be below pitch.pitch_max"),
    ({"turbine": {"hub_height": True}}, r"\[turbine.hub_height\] expected a number, got True"),
    ({"blade": {"airfoil": ""}}, r"\[blade.airfoil\] expected a non-empty string"),
])
def test_with_changes_validates_as_a_turbine_file_does(turbine, changes, expect):
    with pytest.raises(ParameterError, match=expect):
        with_changes(turbine, **changes)


def test_with_changes_keeps_si_values(turbine):
    t = with_changes(turbine, turbine={"hub_height": 30}, tower={"E": 1e11, "mass": np.array(turbine.tower.mass) * 2})
    assert t.turbine.hub_height == 30.0 and t.tower.E == 1e11
    assert t.tower.mass == pytest.approx(2 * turbine.tower.mass)
    assert not t.tower.mass.flags.writeable


# ---- shipped names, kinds, schema 2 ------------------------------------------------------------

UNIFORM = Path(__file__).resolve().parent / "data" / "uniform_cantilever_schema2.toml"


def test_shipped_name_loads_the_shipped_file(turbine):
    t = load_turbine("khaouch2016")
    assert t.source_file == f"<shipped {DEFAULT_TURBINE}>"
    assert np.array_equal(t.blade.mass, turbine.blade.mass) and t.gearbox.ratio == turbine.gearbox.ratio


def test_the_cli_turbine_option_takes_a_name_or_a_path():
    from wecs_ocp.cli.common import turbine_from
    assert turbine_from(argparse.Namespace(turbine="khaouch2016")).name == "khaouch2016-750kw"
    assert turbine_from(argparse.Namespace(turbine=str(UNIFORM))).name == "uniform-cantilever"


def test_unknown_name_lists_the_shipped_ones():
    with pytest.raises(ParameterError, match=r"'vestas' is not a shipped turbine .*expected one of khaouch2016"):
        load_turbine("vestas")


def test_a_schema1_turbine_has_the_staged_induction_and_dc_motor_kinds(turbine):
    assert (turbine.drivetrain.kind, turbine.generator.kind, turbine.pitch.kind) == ("staged", "induction", "dc-motor")
    assert turbine.drivetrain.ratio == turbine.gearbox.ratio and turbine.schema == 1
    assert turbine.geometry.overhang == 0.0 and turbine.nacelle.yaw_inertia is None and turbine.controller is None
    assert turbine.turbine.cut_in_wind is None
    assert (turbine.blade.form, turbine.tower.form) == ("material", "material")


def test_schema1_stiffness_fields_follow_the_material(turbine):
    b, tw = turbine.blade, turbine.tower
    assert np.array_equal(b.EI_flap, b.E * b.I_flap) and np.array_equal(b.GJ, b.G * b.J)
    assert b.rotary_flap + b.rotary_edge == pytest.approx(b.torsional_inertia, rel=1e-15)
    assert b.rotary_flap / b.rotary_edge == pytest.approx(b.I_flap / b.I_edge, rel=1e-14)
    assert np.array_equal(tw.EI_fa, tw.E * tw.I) and np.array_equal(tw.EI_ss, tw.EI_fa)
    t = with_changes(turbine, tower={"E": 1e11}, blade={"I_flap": [1e-4, 1e-4, 1e-4]})
    assert t.tower.EI_ss == pytest.approx(1e11 * tw.I) and t.blade.EI_flap == pytest.approx(b.E * 1e-4)


def test_schema2_file_values_and_kinds():
    t = load_turbine(UNIFORM)
    assert t.schema == 2 and (t.drivetrain.kind, t.generator.kind, t.pitch.kind) == ("ratio", "variable-speed", "second-order")
    assert t.grid is None and t.drivetrain.ratio == 90.0 and t.generator.rated_speed == pytest.approx(1350 * math.pi / 30)
    assert t.geometry.precone == pytest.approx(math.radians(-2.5)) and t.geometry.overhang == -4.0
    assert t.nacelle.yaw_inertia == 6e5 and t.nacelle.cm_vertical == 1.2
    assert t.turbine.rated_rotor_speed == pytest.approx(15 * math.pi / 30) and t.turbine.cut_out_wind == 25.0
    assert t.controller.PC_GS_angles == pytest.approx(np.radians([0, 5, 10])) and t.controller.VS_MaxTq is None
    assert t.assumptions == ("generator.converter_time_constant: a test of the assumptions list",)
    assert t.blade.damping_ratio_flap == pytest.approx([0.005, 0.005])
    assert t.blade.airfoil == "NACA4415" and t.blade.section_airfoils[-1][1][0].endswith("naca4415_polar.csv")
    with pytest.raises(ParameterError, match=r"has a 'ratio' drivetrain, which has no gearbox"):
        _ = t.gearbox


def test_schema2_scales_multiply_the_stations():
    text = UNIFORM.read_text().replace('mass_scale = { value = 1.0', 'mass_scale = { value = 1.05')
    text = text.replace('[blade.structure]', 'flap_stiffness_scale = { value = 0.9, unit = "-", source = "t" }\n'
                        'edge_stiffness_scale = { value = 1.1, unit = "-", source = "t" }\n[blade.structure]')
    t = load_turbine(write_to(text))
    assert t.blade.total_mass == pytest.approx(1.05 * 300 * 40, rel=1e-14)
    assert t.blade.EI_flap == pytest.approx(0.9e9) and t.blade.EI_edge == pytest.approx(4.4e9)


def test_schema2_linear_mass_density_keeps_the_blade_mass_exact():
    text = UNIFORM.read_text().replace("mass_per_length = { value = [300.0, 300.0, 300.0]",
                                       "mass_per_length = { value = [500.0, 260.0, 100.0]")
    t = load_turbine(write_to(text))
    assert t.blade.total_mass == pytest.approx(20 * (500 + 260) / 2 + 20 * (260 + 100) / 2, rel=1e-14)


def test_schema2_torsion_with_gj():
    text = UNIFORM.read_text().replace("[blade.structure]\n", "damping_ratio_torsion = { value = [0.01], unit = \"-\", "
                                       "source = \"t\" }\n[blade.structure]\nGJ = { value = [2e8, 2e8, 2e8], unit = "
                                       "\"N*m^2\", source = \"t\" }\ntorsional_inertia_per_length = { value = [20.0, 20.0, "
                                       "20.0], unit = \"kg*m\", source = \"t\" }\n")
    t = load_turbine(write_to(text))
    assert not t.blade.rigid_torsion and t.blade.torsional_inertia.sum() == pytest.approx(800.0)


def write_to(text):
    d = Path(tempfile.mkdtemp())
    p = d / "schema2.toml"
    # the test file's relative airfoil path starts from tests/data
    p.write_text(text.replace("../../wecs_ocp/data/naca4415_polar.csv", str(UNIFORM.parents[2] / "wecs_ocp" / "data"
                                                                              / "naca4415_polar.csv")))
    return p


@pytest.mark.parametrize("old, new, expect", [
    ("schema = 2", "schema = 3", r"\[schema\] expected schema = 1 or schema = 2, got 3"),
    ('kind = "ratio"', 'kind = "belt"', r"\[drivetrain.kind\] expected one of 'staged', 'ratio', got 'belt'"),
    ('kind = "variable-speed"', 'kind = "dc"', r"\[generator.kind\] expected one of 'induction', 'variable-speed'"),
    ('kind = "second-order"', 'kind = "hydraulic"', r"\[pitch.kind\] expected one of 'dc-motor', 'second-order'"),
    ('precone = { value = -2.5, unit = "deg"', 'precone = { value = -2.5, unit = "m"',
     r"\[geometry.precone\] unit 'm' is not accepted; expected one of \['deg', 'rad'\]"),
    ('tower_base_height = { value = 0.0', 'tower_base_heigth = { value = 0.0',
     r"\[geometry.tower_base_heigth\] unknown key. Did you mean 'tower_base_height'\?"),
    ('yaw_inertia = { value = 6.0e5', 'yaw_inertia = { value = -6.0e5', r"\[nacelle.yaw_inertia\] expected a positive value"),
    ('cut_in_wind = { value = 3.0, unit = "m/s", source = "test value" }\n', '', r"\[turbine.cut_in_wind\] missing key"),
    ('sections = 12', 'sections = 0', r"\[blade.sections\] expected the number of equal model sections"),
    ('span_fraction = { value = [0.0, 0.5, 1.0]', 'span_fraction = { value = [0.0, 0.5, 0.9]',
     r"\[blade.structure.span_fraction\] expected at least two strictly increasing stations from 0 to 1.0"),
    ('EI_flap = { value = [1.0e9, 1.0e9, 1.0e9]', 'EI_flap = { value = [1.0e9, 1.0e9]',
     r"\[blade.structure.EI_flap\] has 2 entries but blade.structure.span_fraction has 3"),
    ('EI_edge = { value = [4.0e9, 4.0e9, 4.0e9]', 'EI_edge = { value = [4.0e9, 0.0, 4.0e9]',
     r"\[blade.structure.EI_edge\] expected a positive value, got 0.0"),
    ('tip_radius = { value = 41.0, unit = "m", source = "test value" }\n', '', r"\[blade.tip_radius\] missing key"),
    ('tip_radius = { value = 41.0', 'tip_radius = { value = 42.0',
     r"\[blade.aero.span\] the aero stations end at 40.0 m from the root but the blade is tip_radius - hub_radius = 41.0 m"),
    ('pitch_axis = { value = [0.5, 0.3, 0.25]', 'pitch_axis = { value = [0.5, 0.3]',
     r"\[blade.structure.pitch_axis\] has 2 entries but blade.structure.span_fraction has 3"),
    ('airfoil = ["root", "root", "tip"]', 'airfoil = ["root", "root", "tipp"]',
     r"\[blade.aero.airfoil\] 'tipp' is not an airfoil of \[airfoils\]. Did you mean 'tip'\?"),
    ('airfoil = ["root", "root", "tip"]', 'airfoil = ["root", "tip"]',
     r"\[blade.aero.airfoil\] has 2 entries but blade.aero.span has 3"),
    ('span = { value = [0.0, 20.0, 40.0]', 'span = { value = [0.0, 20.0, 20.0]',
     r"\[blade.aero.span\] expected at least two strictly increasing stations from 0"),
    ('root = "NACA4415"', 'root = "absent.csv"', r"\[airfoils.root\] 'absent.csv' is neither a shipped polar"),
    ('damping_ratio_edge = { value = [0.004]', 'damping_ratio_edge = { value = [-0.004]',
     r"\[blade.damping_ratio_edge\] expected a value >= 0"),
    ('mass_scale = { value = 1.0', 'mass_scale = { value = -1.0', r"\[blade.mass_scale\] expected a positive value"),
    ('[blade.structure]\n', '[blade.structure]\nGJ = { value = [2e8, 2e8, 2e8], unit = "N*m^2", source = "t" }\n',
     r"\[blade.structure.torsional_inertia_per_length\] missing key: a blade with GJ needs"),
    ('[blade.structure]\n', '[blade.structure]\nGJ = { value = [2e8, 2e8, 2e8], unit = "N*m^2", source = "t" }\n'
     'torsional_inertia_per_length = { value = [2.0, 2.0, 2.0], unit = "kg*m", source = "t" }\n',
     r"\[blade.damping_ratio_torsion\] missing key: a blade with GJ needs"),
    ('height = { value = 60.0', 'height = { value = -60.0', r"\[tower.height\] expected a positive value"),
    ('EI_ss = { value = [1.5e11, 1.5e11], unit = "N*m^2", source = "test value" }\n', '',
     r"\[tower.structure.EI_ss\] missing key"),
    ('damping_ratio_fa = { value = [0.01, 0.01]', 'damping_ratio_fa = { value = 0.01',
     r"\[tower.damping_ratio_fa\] expected a non-empty list"),
    ('height_fraction = { value = [0.0, 1.0]', 'height_fraction = { value = [0.1, 1.0]',
     r"\[tower.structure.height_fraction\] expected at least two strictly increasing stations from 0"),
    ('[drivetrain]', '[grid]\nvoltage = { value = 690.0, unit = "V", source = "t" }\n\n[drivetrain]',
     r"\[grid\] an induction generator needs a \[grid\] table and no other generator kind has one"),
    ('[drivetrain]', '[shafts]\n\n[drivetrain]', r"\[shafts\] \[shafts\] belongs to a 'staged' drivetrain"),
    ('ratio = { value = 90.0, unit = "-", source = "test value" }\n', '', r"\[drivetrain.ratio\] missing key"),
    ('efficiency = { value = 0.97', 'efficiency = { value = 97.0',
     r"\[drivetrain.efficiency\] expected a fraction in \(0, 1\], got 97.0"),
    ('efficiency = { value = 0.95', 'efficiency = { value = 95.0', r"\[generator.efficiency\] expected a fraction"),
    ('rated_speed = { value = 1350.0, unit = "rpm"', 'rated_speed = { value = 1350.0, unit = "Hz"',
     r"\[generator.rated_speed\] unit 'Hz' is not accepted"),
    ('natural_frequency = { value = 6.0', 'natural_frequency = { value = 0.0',
     r"\[pitch.natural_frequency\] expected a positive value"),
    ('pitch_min = { value = 0.0, unit = "deg"', 'pitch_min = { value = 95.0, unit = "deg"',
     r"\[pitch.pitch_min\] must be below pitch.pitch_max"),
    ('VS_Rgn2K = {', 'VS_Rgn2k = {', r"\[controller.VS_Rgn2k\] unknown key. Did you mean 'VS_Rgn2K'\?"),
    ('PC_GS_KP = { value = [-0.02, -0.015, -0.01]', 'PC_GS_KP = { value = [-0.02, -0.015]',
     r"\[controller.PC_GS_KP\] has 2 entries but controller.PC_GS_angles has 3"),
    ('source = "made up for the tests, in the form of a ROSCO DISCON.IN"\n', '', r"\[controller.source\] missing key"),
])
def test_schema2_validation_messages(old, new, expect):
    text = UNIFORM.read_text()
    assert old in text, old
    path = write_to(text.replace(old, new, 1))
    with pytest.raises(ParameterError, match=expect) as info:
        load_turbine(path)
    assert str(path) in str(info.value)


def test_staged_drivetrain_in_a_schema2_file():
    """kind = "staged": [shafts] and [gearbox] as in schema 1."""
    one = tomllib_tables(SHIPPED.read_text(), ("shafts", "gearbox"))
    text = UNIFORM.read_text()
    start, end = text.index("[drivetrain]"), text.index("[generator]")
    t = load_turbine(write_to(text[:start] + '[drivetrain]\nkind = "staged"\n\n' + one + text[end:]))
    assert t.drivetrain.kind == "staged" and t.gearbox.ratio == pytest.approx(60.0)


def tomllib_tables(text, names):
    """The text of the tables ``names`` of a turbine file (each up to the next table)."""
    out = []
    for name in names:
        start = text.index(f"[{name}]")
        nxt = text.find("\n[", start + 1)
        out.append(text[start:nxt if nxt > 0 else len(text)] + "\n")
    return "".join(out)


@pytest.mark.parametrize("changes, expect", [
    ({"blade": {"E": [1e9] * 12}}, r"a stiffness-form blade \(schema 2\) has no 'blade.E'"),
    ({"tower": {"I": [1.0] * 10}}, r"a stiffness-form tower \(schema 2\) has no 'tower.I'"),
    ({"grid": {"voltage": 690.0}}, r"the turbine has no \[grid\]"),
    ({"gearbox": {"z_sun": 20}}, r"has a 'ratio' drivetrain, which has no gearbox"),
    ({"blade": {"EI_flap": [1e9] * 11}}, r"\[blade.EI_flap\] has 11 entries but blade.length has 12"),
])
def test_with_changes_on_a_stiffness_form_turbine(changes, expect):
    with pytest.raises(ParameterError, match=expect):
        with_changes(load_turbine(UNIFORM), **changes)


def test_with_changes_edits_schema2_parts():
    t = with_changes(load_turbine(UNIFORM), blade={"EI_flap": [2e9] * 12}, drivetrain={"ratio": 80.0},
                     generator={"rated_torque": 1.6e4})
    assert t.blade.EI_flap == pytest.approx(2e9) and t.drivetrain.ratio == 80.0 and t.generator.rated_torque == 1.6e4


def test_with_changes_rejects_a_derived_field_of_the_material_form(turbine):
    with pytest.raises(ParameterError, match=r"'blade.EI_flap' of a material-form blade \(schema 1\) follows from its "
                                             r"material"):
        with_changes(turbine, blade={"EI_flap": [1.0, 1.0, 1.0]})


def test_info_lists_the_geometry_read_but_not_yet_modelled(turbine):
    from wecs_ocp.cli.info import preset_sizes, turbine_summary
    s = turbine_summary(load_turbine(UNIFORM))
    assert s["not_yet_modelled"]["overhang_m"] == -4.0 and s["not_yet_modelled"]["nacelle_yaw_inertia_kgm2"] == 6e5
    assert s["kinds"] == {"drivetrain": "ratio", "generator": "variable-speed", "pitch": "second-order"}
    assert s["grid_voltage_v"] is None and s["pole_pairs"] is None and s["gear_ratio"] == 90.0
    sizes = preset_sizes(load_turbine(UNIFORM))
    assert sizes["dq"]["n_inputs"] == 5 and sizes["reduced"]["n_inputs"] == 3
    assert sizes["paper"]["n_states"] is None and "use preset 'dq'" in sizes["paper"]["unavailable"]
    one = turbine_summary(turbine)
    assert one["not_yet_modelled"]["precone_rad"] == 0.0 and one["not_yet_modelled"]["nacelle_yaw_inertia_kgm2"] is None
    assert np.array_equal(one["tower"]["section_EI_nm2"], turbine.tower.E * turbine.tower.I)


@pytest.mark.skipif("nrel5mw" not in shipped_turbines(), reason="the shipped nrel5mw.toml arrives with the importer")
def test_shipped_nrel5mw_masses():
    """Jonkman et al. (2009) NREL/TP-500-38060: tower mass 347,460 kg (§6); blade mass 17,740 kg (Table 2-1, from
    ElastoDyn's own node integration: the exact integral of the deck's stations is 0.74 % lower)."""
    t = load_turbine("nrel5mw")
    assert t.tower.mass.sum() == pytest.approx(347_460.0, rel=1e-5)
    assert t.blade.total_mass == pytest.approx(17_740.0, rel=0.01)
    assert t.rotor_radius == pytest.approx(63.0) and t.blade.rigid_torsion
    assert (t.drivetrain.kind, t.generator.kind, t.pitch.kind) == ("ratio", "variable-speed", "ideal")
