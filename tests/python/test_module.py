"""The Python module against the CLI on the same inputs: compare = surfdiff pair, ensemble =
surfdiff ensemble; options are the CLI's; bad input raises InputError with the CLI's message."""
import json
import os
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from conftest import BINARY, cli, data, read_json, scratch

surfdiff = pytest.importorskip("surfdiff")

PAIR = ("pqr_electrostatics/2LZT-ASH66.pqr", "pqr_electrostatics/2LZT-ASP66.pqr")
ZINC = ["zinc_fingers/1zaa1.pdb", "zinc_fingers/1zaa2.pdb", "zinc_fingers/1zaa3.pdb"]
DESCRIPTORS = ["D_phi", "D_sign", "G", "D_phi_all", "D_sign_all", "G_all", "unmapped_fraction", "RMSD"]


def test_compare_equals_the_cli_pair():
    source, target = data(PAIR[0]), data(PAIR[1])
    out = scratch("module_compare")
    cli("pair", source, target, "-o", out + "/cli", "--spacing", "1.5")
    expected = read_json(out + "/cli/result.json")
    r = surfdiff.compare(source, target, spacing=1.5, out_dir=out + "/module")
    for key in ["D_phi", "D_sign", "G", "D_phi_all", "G_all", "unmapped_area", "total_area", "RMSD"]:
        assert r["descriptors"][key] == pytest.approx(expected["descriptors"][key], rel=1e-6), key
    assert r["descriptors"]["units"] == expected["descriptors"]["units"]
    assert r["counts"] == expected["counts"]
    assert r["alignment"]["matched_atoms"] == expected["alignment"]["matched_atoms"]
    assert set(r["times_ms"]) >= {"t_vol", "t_mesh", "t_gvf", "t_map", "t_sub", "t_back", "t_meas", "t_sum"}
    mesh = r["mesh"]
    assert mesh["vertices"].shape == (expected["counts"]["vertices_after_refinement"], 3)
    assert mesh["triangles"].shape == (expected["counts"]["triangles"], 3)
    assert int(mesh["unmapped_triangles"].sum()) == expected["counts"]["unmapped_triangles"]
    for f in ("result.json", "mapped.ply", "mapped.vtp"):
        assert os.path.exists(os.path.join(out, "module", f)), f
    meshio = pytest.importorskip("meshio")
    ply = meshio.read(out + "/cli/mapped.ply")
    np.testing.assert_array_equal(ply.points, mesh["vertices"])
    for name in ["phi_source", "phi_target", "d_phi", "d_sign", "g", "unmapped"]:
        np.testing.assert_array_equal(ply.point_data[name], mesh[name], err_msg=name)


def read_cli_matrix(path):
    return pd.read_csv(path, index_col=0)


def test_ensemble_equals_the_cli_matrices():
    members = [data(p) for p in ZINC]
    out = scratch("module_ensemble")
    cli("ensemble", *members, "-o", out, "--spacing", "1.5", "-q")
    frames = surfdiff.ensemble(members, spacing=1.5, progress=False)
    # Every descriptor the CLI keeps a matrix of (nodes/descriptor_table.cpp), no other.
    assert set(frames) == set(read_json(out + "/summary.json")["descriptors"])
    for name in DESCRIPTORS:
        expected = read_cli_matrix(os.path.join(out, name + ".csv"))
        assert list(frames[name].index) == list(expected.index) == ["1zaa1", "1zaa2", "1zaa3"]
        np.testing.assert_allclose(frames[name].to_numpy(), expected.to_numpy(), rtol=1e-6, err_msg=name)
    assert frames["G"].attrs["summary"]["computed"] == 9  # "all" includes each member onto itself
    # ("against", 0): every member onto the first; the same values as the all-pairs run.
    against = surfdiff.ensemble(members, pairs=("against", 0), spacing=1.5, progress=False)["G"]
    assert against.attrs["summary"]["planned"] == 2
    np.testing.assert_allclose(against.iloc[1:, 0], frames["G"].iloc[1:, 0], rtol=1e-6)
    assert np.isnan(against.iloc[0, 1:]).all()


def cli_option_names(command):
    text = subprocess.run([BINARY, command, "--help"], stdout=subprocess.PIPE, text=True).stdout
    return set(re.findall(r"--([a-z][a-z-]+)", text)) - {"help", "output"}


@pytest.mark.parametrize("command", ["surface", "pair", "ensemble"])
def test_the_options_are_the_clis(command):
    table = surfdiff.option_table(command)
    names = {name for name, _, _ in table}
    expected = cli_option_names(command) - {"model", "source-model", "target-model", "vdb", "dot", "trace", "shard", "view",
                                            "view-frames", "screenshot"}
    if command == "surface":  # the surface command's own potential options (compare() takes them)
        expected -= {"potential", "potential-offset", "apbs-cache"}
    assert names == expected
    defaults = {name: default for name, default, _ in table}
    assert float(defaults["spacing"]) > 0 and defaults["device"] == "auto"
    if command != "surface":
        assert defaults["potential"] == "auto" and defaults["gvf-iterations"] != ""


def error_of(*args):
    run = subprocess.run([BINARY] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert run.returncode != 0
    return run.stderr.strip()


def test_bad_inputs_raise_input_error_with_the_clis_message():
    target = data(PAIR[1])
    missing = os.path.join(scratch("module_bad"), "missing.pdb")
    with pytest.raises(surfdiff.InputError, match="missing.pdb") as e:
        surfdiff.compare(missing, target)
    assert isinstance(e.value, ValueError)
    assert str(e.value) in error_of("pair", missing, target, "-o", scratch("module_bad_cli"))
    with pytest.raises(surfdiff.InputError, match="--spacing") as e:
        surfdiff.surface(target, spacing=-1)
    assert str(e.value) in error_of("surface", target, "-o", missing + ".ply", "--spacing=-1")
    with pytest.raises(surfdiff.InputError, match="--no-such-option"):
        surfdiff.compare(target, target, no_such_option=3)
    with pytest.raises(surfdiff.InputError, match="--gvf-iterations"):
        surfdiff.compare(target, target, gvf_iterations="many")
    with pytest.raises(surfdiff.InputError, match="--pairs"):
        surfdiff.ensemble([target, target], pairs="some")
    with pytest.raises(surfdiff.InputError, match="resume"):
        surfdiff.ensemble([target, target], resume=True)
    with pytest.raises(surfdiff.InputError, match="--threads"):
        surfdiff.ensemble([target, target], threads=-1)
    with pytest.raises(surfdiff.InputError, match="positions"):
        surfdiff.Structure.from_arrays(np.zeros((4, 2)))
    with pytest.raises(surfdiff.InputError, match="radii"):
        surfdiff.Structure.from_arrays(np.zeros((4, 3)), radii=[1.5, 1.5])
    with pytest.raises(surfdiff.InputError, match="member"):
        surfdiff.surface(42)


def pdb_arrays(path):
    """A PDB's atoms as numpy arrays, read by gemmi (alternate locations ' ' and 'A', no waters)."""
    gemmi = pytest.importorskip("gemmi")
    st = gemmi.read_structure(path)
    cols = {k: [] for k in ("positions", "residue_numbers", "residue_names", "atom_names", "chains", "elements")}
    for chain in st[0]:
        for res in chain:
            if res.is_water():
                continue
            for atom in res:
                if atom.altloc not in ("\0", "A"):
                    continue
                cols["positions"].append(atom.pos.tolist())
                cols["residue_numbers"].append(res.seqid.num)
                cols["residue_names"].append(res.name)
                cols["atom_names"].append(atom.name)
                cols["chains"].append(chain.name)
                cols["elements"].append(atom.element.name)
    cols["positions"] = np.array(cols["positions"])
    return cols


def test_numpy_members_give_the_surface_of_their_pdb():
    path = data(ZINC[0])
    from_file = surfdiff.surface(path, spacing=1.5)
    arrays = surfdiff.Structure.from_arrays(**pdb_arrays(path), label="1zaa1")
    from_arrays = surfdiff.surface(arrays, spacing=1.5)
    assert from_file["#V"] == from_arrays["#V"] > 1000
    assert from_file["#Vox"] == from_arrays["#Vox"]
    np.testing.assert_array_equal(from_file["vertices"], from_arrays["vertices"])
    np.testing.assert_array_equal(from_file["triangles"], from_arrays["triangles"])
    assert from_file["normals"].shape == from_file["vertices"].shape
    # Without elements: inferred from the atom names, as for PDB files without an element column.
    no_elements = dict(pdb_arrays(path), elements=None)
    inferred = surfdiff.surface(surfdiff.Structure.from_arrays(**no_elements), spacing=1.5)
    np.testing.assert_array_equal(from_file["vertices"], inferred["vertices"])


def test_the_gil_is_released_while_computing():
    # While ensemble runs on another thread, this one keeps running Python code: with the GIL
    # held for the whole call it would run once or twice (a C regex holding the GIL for 4 s let
    # such a loop run once) until the call ended.
    import threading
    import time
    members = [data(p) for p in ZINC]
    result = {}
    worker = threading.Thread(target=lambda: result.update(
        surfdiff.ensemble(members, spacing=1.5, threads=1, progress=False)))
    worker.start()
    iterations = 0
    while worker.is_alive():
        iterations += 1
        time.sleep(0.005)
    worker.join()
    assert result["G"].attrs["summary"]["computed"] == 9
    assert iterations >= 10


def test_ensemble_on_every_device():
    # device="all" as on the command line; PoCL offers two devices when told before it starts,
    # so the call runs in a process of its own.
    members = [data(f"zinc_fingers/{n}.pdb") for n in ("1ard", "1znf", "5znf")]
    code = ("import json, sys, surfdiff\n"
            "f = surfdiff.ensemble(sys.argv[1:], spacing=1.5, progress=False, device='all')\n"
            "print(json.dumps({'pairs': f['G'].attrs['summary']['device_pairs'],"
            " 'G': f['G'].values.tolist()}))\n")
    env = dict(os.environ, POCL_DEVICES="pthread pthread")
    out = subprocess.run([sys.executable, "-c", code, *members], env=env, stdout=subprocess.PIPE, text=True,
                         check=True).stdout
    got = json.loads(out.splitlines()[-1])
    assert len(got["pairs"]) == 2 and sum(got["pairs"]) == 6, got["pairs"]
    one = surfdiff.ensemble(members, spacing=1.5, progress=False)["G"].values
    np.testing.assert_array_equal(np.array(got["G"]), one)
