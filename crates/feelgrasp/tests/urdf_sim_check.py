"""Loads an exported URDF in PyBullet and MuJoCo and compares what they read
with what feelgrasp wrote; recomputes the links' mass properties from the
same shapes and density with MuJoCo's capsule, box, cylinder and ball
formulas and trimesh's mesh integrals, combined here.

Usage: python3 urdf_sim_check.py HAND.urdf EXPECT.json
EXPECT.json: {"density": kg/m^3,
              "links": {name: {"mass": kg, "com": [3], "inertia": [9, row major],
                               "shapes": [{"type": "capsule", "a": [3], "b": [3], "radius": r}
                                          | {"type": "sphere", "center": [3], "radius": r}
                                          | {"type": "box", "pos": [3], "quat": [w, x, y, z], "half": [3]}
                                          | {"type": "cylinder", "pos": [3], "quat": [w, x, y, z],
                                             "radius": r, "half_length": h}
                                          | {"type": "mesh", "file": path}]}}}
Prints one JSON object of counts and largest errors (relative for masses and
inertia tensors, metres for centres of mass) and exits 0; the caller holds
the tolerances.
"""
import json
import os
import sys
import tempfile

import mujoco
import numpy as np
import pybullet
import trimesh


def tensor(principal, rot):
    """Inertia tensor from principal moments and the rotation to their axes."""
    return rot @ np.diag(principal) @ rot.T


def rel(theirs, ours):
    scale = max(np.linalg.norm(ours), 1e-300)
    return float(np.linalg.norm(np.asarray(theirs) - np.asarray(ours)) / scale)


def quiet_call(f):
    """Runs f with the C-level stdout sent to a file; returns (result, text)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 1)
        try:
            out = f()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        tmp.seek(0)
        text = tmp.read().decode("utf-8", "replace")
    return out, text


def check_pybullet(urdf, links, report):
    client = pybullet.connect(pybullet.DIRECT)
    body, log = quiet_call(
        lambda: pybullet.loadURDF(
            urdf, flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
        )
    )
    report["pybullet_mesh_failures"] = log.count("cannot extract anything useful")
    report["pybullet_visual_shapes"] = len(pybullet.getVisualShapeData(body, physicsClientId=client))
    names = {-1: pybullet.getBodyInfo(body, physicsClientId=client)[0].decode()}
    for j in range(pybullet.getNumJoints(body, physicsClientId=client)):
        names[j] = pybullet.getJointInfo(body, j, physicsClientId=client)[12].decode()
    mass_err = com_err = inertia_err = 0.0
    total = 0.0
    for index, name in names.items():
        info = pybullet.getDynamicsInfo(body, index, physicsClientId=client)
        want = links[name]
        total += info[0]
        mass_err = max(mass_err, abs(info[0] - want["mass"]) / max(want["mass"], 1e-300))
        if want["mass"] > 0:
            rot = np.array(pybullet.getMatrixFromQuaternion(info[4])).reshape(3, 3)
            inertia = tensor(info[2], rot)
            com_err = max(com_err, float(np.max(np.abs(np.array(info[3]) - want["com"]))))
            inertia_err = max(inertia_err, rel(inertia, np.array(want["inertia"]).reshape(3, 3)))
    report["pybullet_links"] = len(names)
    report["pybullet_total_mass"] = total
    report["pybullet_mass_error"] = mass_err
    report["pybullet_com_error"] = com_err
    report["pybullet_inertia_error"] = inertia_err
    pybullet.disconnect(client)


def body_tensor(model, b):
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[b])
    return tensor(model.body_inertia[b], rot.reshape(3, 3))


def check_mujoco(urdf, links, report):
    model = mujoco.MjModel.from_xml_path(urdf)
    report["mujoco_meshes"] = int(model.nmesh)
    report["mujoco_bodies"] = int(model.nbody) - 1
    report["mujoco_total_mass"] = float(mujoco.mj_getTotalmass(model))
    mass_err = com_err = inertia_err = 0.0
    for name, want in links.items():
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if b < 0:
            raise SystemExit(f"MuJoCo has no body {name}")
        mass_err = max(mass_err, abs(model.body_mass[b] - want["mass"]) / max(want["mass"], 1e-300))
        if want["mass"] > 0:
            com_err = max(com_err, float(np.max(np.abs(model.body_ipos[b] - want["com"]))))
            inertia_err = max(inertia_err, rel(body_tensor(model, b), np.array(want["inertia"]).reshape(3, 3)))
    report["mujoco_mass_error"] = mass_err
    report["mujoco_com_error"] = com_err
    report["mujoco_inertia_error"] = inertia_err


def fmt(v):
    return " ".join(repr(float(x)) for x in v)


def geom_xml(s, density):
    d = f'density="{density!r}"'
    t = s["type"]
    if t == "capsule":
        return f'<geom type="capsule" fromto="{fmt(s["a"] + s["b"])}" size="{s["radius"]!r}" {d}/>'
    if t == "sphere":
        return f'<geom type="sphere" pos="{fmt(s["center"])}" size="{s["radius"]!r}" {d}/>'
    if t == "box":
        return f'<geom type="box" pos="{fmt(s["pos"])}" quat="{fmt(s["quat"])}" size="{fmt(s["half"])}" {d}/>'
    if t == "cylinder":
        size = f'{s["radius"]!r} {s["half_length"]!r}'
        return f'<geom type="cylinder" pos="{fmt(s["pos"])}" quat="{fmt(s["quat"])}" size="{size}" {d}/>'
    raise SystemExit(f"unknown shape {t}")


def shape_properties(shapes, density):
    """(mass, centre of mass, inertia about it) of every shape: primitives by
    MuJoCo's formulas (each shape a free body at the origin), meshes by
    trimesh's integrals (MuJoCo's mesh inertia is off by 1e-4 for small
    meshes, so it is not used)."""
    prims = [s for s in shapes if s["type"] != "mesh"]
    out = []
    if prims:
        bodies = "".join(
            f'<body name="s{k}"><freejoint/>{geom_xml(s, density)}</body>' for k, s in enumerate(prims)
        )
        model = mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{bodies}</worldbody></mujoco>")
        for k in range(len(prims)):
            b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"s{k}")
            out.append((float(model.body_mass[b]), np.array(model.body_ipos[b]), body_tensor(model, b)))
    for s in shapes:
        if s["type"] == "mesh":
            mesh = trimesh.load(s["file"], force="mesh")
            mesh.density = density
            out.append((float(mesh.mass), np.array(mesh.center_mass), np.array(mesh.moment_inertia)))
    return out


def combine(parts):
    """One solid from several: masses add, the centre of mass is their
    weighted mean, inertias move to it by the parallel-axis theorem."""
    total = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / total
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    return total, com, inertia


def check_independent(links, density, report):
    """The links' mass properties recomputed from their shapes."""
    mass_err = com_err = inertia_err = 0.0
    solid = 0
    meshes = 0
    for want in links.values():
        if not want["shapes"]:
            continue
        solid += 1
        meshes += sum(1 for s in want["shapes"] if s["type"] == "mesh")
        m, c, i = combine(shape_properties(want["shapes"], density))
        mass_err = max(mass_err, abs(m - want["mass"]) / want["mass"])
        com_err = max(com_err, float(np.max(np.abs(c - want["com"]))))
        inertia_err = max(inertia_err, rel(i, np.array(want["inertia"]).reshape(3, 3)))
    report["recomputed_links"] = solid
    report["recomputed_meshes"] = meshes
    report["recomputed_mass_error"] = mass_err
    report["recomputed_com_error"] = com_err
    report["recomputed_inertia_error"] = inertia_err


def main():
    urdf, expect = sys.argv[1], sys.argv[2]
    data = json.load(open(expect))
    links = data["links"]
    report = {}
    check_pybullet(urdf, links, report)
    check_mujoco(urdf, links, report)
    check_independent(links, data["density"], report)
    print(json.dumps(report))


if __name__ == "__main__":
    main()
