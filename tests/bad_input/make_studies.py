#!/usr/bin/env python3
"""Writes the bad study files of tests/bad_input/studies/ from good_beam.toml, one defect each,
and studies.tsv, the catalogue bad_input_test.cpp checks them against. Rerun after changing
good_beam.toml or the list below, and commit the files it writes.

Each case: (file, description, edit, reason, key, marker). `edit` turns the good study's text
into the bad one; `reason` is a substring of the message; `key` the key or table the message
must name ("-": none); `marker` a string whose first line in the bad file is the line the
message must give (None: the message names no line, e.g. a missing table)."""
import os
import re

here = os.path.dirname(os.path.abspath(__file__))
folder = os.path.join(here, "studies")
good = open(os.path.join(folder, "good_beam.toml")).read()
# the good study without its own header comment
body = good[good.index("[model]"):]


def sub(old, new):
    def edit(text):
        assert old in text, old
        return text.replace(old, new, 1)
    return edit


def drop(block):
    return sub(block, "")


cases = [
    ("unknown_key.toml", "[material] holds a key that is not one of name, E, nu, density (a typo of E).",
     sub("nu = 0.3\n", "nu = 0.3\nyoung = 210000.0\n"), "unknown key 'young' in [material]", "young", "young ="),
    ("unknown_table.toml", "A table the study file does not know ([materials] for [material]).",
     sub("[mesh]\n", "[materials]\nE = 1.0\n\n[mesh]\n"), "unknown key 'materials'", "materials", "[materials]"),
    ("wrong_type_number.toml", "E given as a string.",
     sub("E = 210000.0", 'E = "steel"'), "[material].E must be a number", "E", "E ="),
    ("wrong_type_vector.toml", "A load force given as one number instead of three.",
     sub("force = [0, 0, -100]", "force = -100"), "force must be an array of 3 numbers", "force", "force = -100"),
    ("wrong_type_boolean.toml", "[mesh] quality given as a string.",
     sub("order = 1\n", 'order = 1\nquality = "yes"\n'), "quality must be true or false", "quality", "quality ="),
    ("wrong_type_integer.toml", "[mesh] order given as 1.5.",
     sub("order = 1\n", "order = 1.5\n"), "order must be an integer", "order", "order ="),
    ("integer_out_of_range.toml", "[loop] max_iterations = 2^32 + 1 (would wrap to 1 as a 32-bit integer).",
     sub("[output]", "[loop]\nmax_iterations = 4294967297\n\n[output]"), "max_iterations", "max_iterations",
     "max_iterations ="),
    ("missing_region.toml", "[[fixed]] names a region no [[region]] defines.",
     sub('[[fixed]]\nregion = "root"', '[[fixed]]\nregion = "base"'), "region 'base' is not defined", "region",
     'region = "base"'),
    ("region_selects_nothing.toml", "The tip plane lies at x = 20, beyond the 10-long beam: it selects no face.",
     sub("point = [10, 0, 0]", "point = [20, 0, 0]"), "'tip' selects no face", "tip", '[[region]]\nname = "tip"'),
    ("load_on_fixed_region.toml", "The load acts on the region that is fixed in every component: it would go "
     "straight into the support and load nothing.",
     sub('[[load]]\nregion = "tip"', '[[load]]\nregion = "root"'), "is fixed in all components", "region",
     'region = "root"\nforce'),
    ("units_missing.toml", "No [units] table: feaprep does not guess whether E is in MPa or Pa.",
     drop('[units]\nlength = "mm"\nforce = "N"\n\n'), "missing [units]", "units", None),
    ("unit_unknown.toml", "A length unit feaprep does not know.",
     sub('length = "mm"', 'length = "furlong"'), "unknown length unit 'furlong'", "length", "length ="),
    ("unit_missing_force.toml", "[units] without its force unit.",
     sub('force = "N"\n', ""), "[units] needs 'force'", "force", "[units]"),
    ("missing_material.toml", "No [material] table.",
     drop("[material]\nE = 210000.0\nnu = 0.3\n\n"), "missing [material]", "material", None),
    ("missing_surface_key.toml", "[model] without its surface.",
     sub('surface = "beam.off"\n', 'name = "beam"\n'), "[model] needs 'surface'", "surface", "[model]"),
    ("surface_not_found.toml", "The surface file does not exist.",
     sub('"beam.off"', '"nowhere.off"'), "does not exist", "surface", "surface ="),
    ("toml_syntax_error.toml", "A table header without its closing bracket.",
     sub("[mesh]\n", "[mesh\n"), "line", "-", "[mesh"),
    ("duplicate_region.toml", "Two regions with the same name.",
     sub('name = "tip"', 'name = "root"'), "region 'root' is defined twice", "root", '[[region]]\nname = "root"\nplane = { point = [10'),
    ("no_fixed.toml", "No [[fixed]] table: the beam could move freely.",
     drop('[[fixed]]\nregion = "root"\n\n'), "[[fixed]]", "fixed", None),
    ("poisson_out_of_range.toml", "nu = 0.5 (incompressible: the elasticity matrix is singular).",
     sub("nu = 0.3", "nu = 0.5"), "Poisson's ratio nu must lie in (-1, 0.5)", "nu", "[material]"),
    ("modulus_infinite.toml", "E = inf (TOML allows it).",
     sub("E = 210000.0", "E = inf"), "must be a finite number", "E", "E ="),
    ("poisson_nan.toml", "nu = nan (TOML allows it).",
     sub("nu = 0.3", "nu = nan"), "must be a finite number", "nu", "nu ="),
    ("load_two_kinds.toml", "One [[load]] with both a force and a pressure.",
     sub("force = [0, 0, -100]", "force = [0, 0, -100]\npressure = 1.0"), "needs exactly one of force, traction, pressure", "pressure", "[[load]]"),
    ("region_two_selectors.toml", "One [[region]] with two selectors.",
     sub('name = "tip"\nplane', 'name = "tip"\nbox = { min = [0, 0, 0], max = [1, 1, 1] }\nplane'), "needs exactly one of plane, box",
     "tip", '[[region]]\nname = "tip"'),
    ("region_no_selector.toml", "A [[region]] with a name and no selector.",
     sub('name = "tip"\nplane = { point = [10, 0, 0], normal = [1, 0, 0] }', 'name = "tip"'), "needs exactly one of plane, box",
     "tip", '[[region]]\nname = "tip"'),
    ("component_unknown.toml", "A fixed component that is not x, y or z.",
     sub('region = "root"\n', 'region = "root"\ncomponents = ["w"]\n', ), "components", "components",
     "components ="),
    ("gravity_without_density.toml", "[gravity] with a material of density 0.",
     sub("[mesh]\n", "[gravity]\nacceleration = [0, 0, -9810]\n\n[mesh]\n"), "density", "density", "[gravity]"),
    ("mesh_size_negative.toml", "A negative element size.",
     sub("size = 1.0", "size = -1.0"), "size must be >= 0", "size", "[mesh]"),
    ("loop_region_zone_unknown.toml", "[loop] region_zones names a region that does not exist.",
     sub("[output]", "[loop]\nregion_zones = { nowhere = 0.1 }\n\n[output]"), "'nowhere', which is not a [[region]]",
     "region_zones", "region_zones ="),
    ("floating_body.toml", "The part is two bodies (two_beams.off: the beam and a copy at x = 20..30); "
     "the supports and the load act on the first only, so the second floats.",
     sub('"beam.off"', '"two_beams.off"'), "piece 2 (x 20..30, y 0..1, z 0..1) is not held at all", "-", None),
    ("underconstrained.toml", "Only x is held at the root: the beam can still move in y and z and rotate.",
     sub('region = "root"\n', 'region = "root"\ncomponents = ["x"]\n'), "rigid-body motion(s) free", "[[fixed]]",
     None),
]

# two_beams.off: beam.off and a copy moved to x = 20..30 (two components)
beam = open(os.path.join(folder, "beam.off")).read().split("\n")
nv, nf, _ = (int(x) for x in beam[1].split())
verts = [tuple(float(c) for c in beam[2 + i].split()) for i in range(nv)]
tris = [tuple(int(c) for c in beam[2 + nv + i].split()[1:]) for i in range(nf)]
with open(os.path.join(folder, "two_beams.off"), "w") as f:
    f.write("OFF\n%d %d 0\n" % (2 * nv, 2 * nf))
    for dx in (0, 20):
        for x, y, z in verts:
            f.write("%g %g %g\n" % (x + dx, y, z))
    for off in (0, nv):
        for t in tris:
            f.write("3 %d %d %d\n" % tuple(i + off for i in t))

rows = []
names = set()
for name, description, edit, reason, key, marker in cases:
    assert name not in names, name
    names.add(name)
    text = edit(body)
    header = "# BAD STUDY (tests/bad_input/make_studies.py): " + description + "\n"
    text = header + text
    with open(os.path.join(folder, name), "w") as f:
        f.write(text)
    line = -1
    if marker is not None:
        at = text.find(marker, len(header))  # not in the header comment
        assert at >= 0, (name, marker)
        line = text[:at].count("\n") + 1
    rows.append((name, reason, key, str(line), description))

with open(os.path.join(here, "studies.tsv"), "w") as f:
    f.write("# Bad study files for `feaprep solve STUDY`, written by make_studies.py from studies/good_beam.toml.\n")
    f.write("# Columns (tab-separated): file, reason (substring of the message), key or table the message names "
            "(\"-\": not checked), line the message gives (-1: none), description.\n")
    f.write("good_beam.toml\t-\t-\t-1\tCONTROL: must solve and write its result.\n")
    for r in rows:
        f.write("\t".join(r) + "\n")
print(f"{len(rows)} bad studies written")
