#!/usr/bin/env python3
"""Generate urdf/scene.xml (the MuJoCo world) from urdf/baxter_right_arm.urdf.

Usage: python scripts/make_scene.py [--urdf urdf/baxter_right_arm.urdf] [--out urdf/scene.xml]

Every URDF link becomes a MuJoCo body with the same name whose frame IS the link frame (body pos/quat =
the joint origin, hinge axis = the URDF axis), so MuJoCo body poses equal URDF forward kinematics; a
test compares them with KDL. Inertials are rotated into the link frame and written as fullinertia.
Added here, not in the URDF: position servos on the seven arm joints, a soft contact pair between the
stylus tip and the phone screen, the table, the phone, the screen texture, lights and cameras.

Only the Python standard library is used, so the script runs before anything is built.
"""

from __future__ import annotations

import argparse
import math
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

ARM_JOINTS = ("right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2")
# Position-servo gains (N m / rad, N m s / rad). Chosen for a ~3-6 Hz closed-loop bandwidth on each
# joint (kp / reflected inertia) with near-critical damping, stable at the 2 ms timestep; the servo
# runs on top of gravity compensation (see GRAVITY_COMPENSATION), as Baxter's own joint controller does.
KP = {"right_s0": 1500, "right_s1": 2500, "right_e0": 800, "right_e1": 800,
      "right_w0": 150, "right_w1": 150, "right_w2": 60}
KV = {"right_s0": 150, "right_s1": 200, "right_e0": 60, "right_e1": 60,
      "right_w0": 8, "right_w1": 8, "right_w2": 3}
# Reflected rotor inertia (kg m^2) of Baxter's series-elastic actuators is not published; a small
# armature keeps the wrist's tiny link inertias from making the servo stiff at dt = 2 ms.
ARMATURE = {"right_s0": 0.05, "right_s1": 0.05, "right_e0": 0.03, "right_e1": 0.03,
            "right_w0": 0.01, "right_w1": 0.01, "right_w2": 0.01}

# --- The phone (metres, in Baxter's base frame: x forward, y left, z up; floor at z = -0.93). ---
TABLE_TOP_Z = -0.20          # table surface
TABLE_CENTER = (0.78, -0.30)  # table centre (x, y); the table is 0.8 x 1.0 m
PHONE_SIZE = (0.150, 0.072, 0.008)  # length (screen up-down), width (screen left-right), thickness
PHONE_CENTER_XY = (0.72, -0.40)      # phone centre on the table; its screen's "up" points along +x
# Active display area: 0.1 mm pixels, 640 x 1380 px = 64.0 x 138.0 mm (device pixel ratio 2 on a
# 320 x 690 CSS-pixel viewport: the original web game's small-screen layout is 280 CSS px wide).
SCREEN_PX = (640, 1380)      # width, height in pixels
PIXEL_PITCH = 0.0001         # metres a pixel
SCREEN_GLASS = 0.003         # the glass (and bezel) over the phone's body: 3 mm

# --- Cameras ---
# Baxter's cuff camera streams 1280x800 natively and 640x400 / 320x200 binned modes (16:10). Its
# published calibration at 640x400 has fx ~ 404 px, i.e. a vertical field of view of
# 2 atan(200 / 404) = 52.7 deg and a horizontal one of 2 atan(320 / 404) = 76.8 deg; lens distortion is
# not modelled. MuJoCo cameras take the vertical fovy; the horizontal one follows from width/height.
HAND_CAMERA_FOVY = 52.7
OFFSCREEN = (1280, 960)      # largest render size


def rpy_to_matrix(r, p, y):
    """URDF rpy (fixed axes x, then y, then z): R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def matrix_to_quat(m):
    """Rotation matrix -> unit quaternion (w, x, y, z), w >= 0 (Shepperd's method)."""
    t = m[0][0] + m[1][1] + m[2][2]
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = [0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s]
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        q = [(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s]
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        q = [(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s]
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        q = [(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s]
    n = math.sqrt(sum(c * c for c in q))
    q = [c / n for c in q]
    return q if q[0] >= 0 else [-c for c in q]


def fmt(values, digits=12):
    return " ".join(f"{v:.{digits}g}" if abs(v) > 1e-15 else "0" for v in values)


def parse_origin(el):
    """<origin xyz rpy> of an element (absent = identity) -> (xyz, rotation matrix)."""
    o = el.find("origin") if el is not None else None
    xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
    rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
    return xyz, rpy_to_matrix(*rpy)


def materials_of(robot):
    return {m.get("name"): m.find("color").get("rgba") for m in robot.findall("material")
            if m.find("color") is not None}


def geom_xml(shape_parent, rgba, attrs):
    """URDF <visual>/<collision> -> a MuJoCo <geom> element (primitives only), or None for meshes."""
    xyz, rot = parse_origin(shape_parent)
    g = shape_parent.find("geometry")
    if g is None or len(g) == 0:
        return None
    s = g[0]
    if s.tag == "box":
        size = [float(v) / 2 for v in s.get("size").split()]
        kind = "box"
    elif s.tag == "cylinder":
        size = [float(s.get("radius")), float(s.get("length")) / 2]
        kind = "cylinder"
    elif s.tag == "sphere":
        size = [float(s.get("radius"))]
        kind = "sphere"
    elif s.tag == "capsule":
        size = [float(s.get("radius")), float(s.get("length")) / 2]
        kind = "capsule"
    else:  # mesh: our URDF has none; skip rather than invent geometry
        return None
    e = ET.Element("geom", {"type": kind, "size": fmt(size), "pos": fmt(xyz), "quat": fmt(matrix_to_quat(rot))})
    if rgba:
        e.set("rgba", rgba)
    for k, v in attrs.items():
        e.set(k, v)
    return e


def inertial_xml(link):
    inertial = link.find("inertial")
    if inertial is None:
        return None
    xyz, rot = parse_origin(inertial)
    mass = float(inertial.find("mass").get("value"))
    i = inertial.find("inertia")
    ixx, iyy, izz = (float(i.get(k, 0)) for k in ("ixx", "iyy", "izz"))
    ixy, ixz, iyz = (float(i.get(k, 0)) for k in ("ixy", "ixz", "iyz"))
    tensor = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    # I_link = R I R^T: the URDF gives the tensor in the inertial frame, MuJoCo wants it in the body's.
    ri = [[sum(rot[a][k] * tensor[k][b] for k in range(3)) for b in range(3)] for a in range(3)]
    il = [[sum(ri[a][k] * rot[b][k] for k in range(3)) for b in range(3)] for a in range(3)]
    return ET.Element("inertial", {"pos": fmt(xyz), "mass": fmt([mass]),
                                   "fullinertia": fmt([il[0][0], il[1][1], il[2][2], il[0][1], il[0][2], il[1][2]])})


def build_robot(urdf_path: Path, worldbody: ET.Element) -> dict:
    robot = ET.parse(urdf_path).getroot()
    rgba_of = materials_of(robot)
    links = {link.get("name"): link for link in robot.findall("link")}
    joints = robot.findall("joint")
    children = {}
    child_links = set()
    for j in joints:
        parent, child = j.find("parent").get("link"), j.find("child").get("link")
        children.setdefault(parent, []).append(j)
        child_links.add(child)
    roots = [n for n in links if n not in child_links]
    if roots != ["base"]:
        raise SystemExit(f"{urdf_path}: expected one root link 'base', found {roots}")
    limits = {}

    def link_rgba(el):
        m = el.find("material")
        if m is None:
            return None
        c = m.find("color")
        return c.get("rgba") if c is not None else rgba_of.get(m.get("name"))

    def fill(body, link_name):
        link = links[link_name]
        inertial = inertial_xml(link)
        if inertial is not None:
            body.append(inertial)
        for v in link.findall("visual"):
            g = geom_xml(v, link_rgba(v), {"group": "0", "contype": "0", "conaffinity": "0", "mass": "0"})
            if g is not None:
                body.append(g)
        for k, c in enumerate(link.findall("collision")):
            g = geom_xml(c, None, {"group": "3", "contype": "1", "conaffinity": "0", "mass": "0"})
            if g is None:
                continue
            if link_name == "stylus" and g.get("type") == "sphere":
                # The rubber ball tip: the touchscreen listens to it (contact pair below); it also rests
                # on the phone's bezel and the table like any other arm geom.
                g.set("name", "stylus_tip_geom")
            else:
                g.set("name", f"{link_name}_collision{k}")
            body.append(g)
        for j in children.get(link_name, []):
            child = j.find("child").get("link")
            xyz, rot = parse_origin(j)
            cb = ET.SubElement(body, "body", {"name": child, "pos": fmt(xyz), "quat": fmt(matrix_to_quat(rot))})
            jt = j.get("type")
            if jt in ("revolute", "continuous", "prismatic"):
                axis = (j.find("axis").get("xyz") if j.find("axis") is not None else "1 0 0")
                attrs = {"name": j.get("name"), "type": "slide" if jt == "prismatic" else "hinge", "axis": axis,
                         "pos": "0 0 0"}
                lim = j.find("limit")
                if lim is not None and jt != "continuous":
                    lo, hi = float(lim.get("lower")), float(lim.get("upper"))
                    attrs.update(limited="true", range=fmt([lo, hi]))
                    limits[j.get("name")] = (lo, hi, float(lim.get("effort", 0)))
                dyn = j.find("dynamics")
                if dyn is not None:
                    attrs["damping"] = dyn.get("damping", "0")
                    if float(dyn.get("friction", 0)) > 0:
                        attrs["frictionloss"] = dyn.get("friction")
                if j.get("name") in ARMATURE:
                    attrs["armature"] = fmt([ARMATURE[j.get("name")]])
                ET.SubElement(cb, "joint", attrs)
            elif jt != "fixed":
                raise SystemExit(f"{urdf_path}: joint {j.get('name')} has unsupported type {jt}")
            fill(cb, child)
            if child == "right_hand_camera":
                # MuJoCo cameras look along their -z with y up; the URDF camera frame looks along +z
                # with image y down (optical convention): a half turn about x maps one onto the other.
                ET.SubElement(cb, "camera", {"name": "right_hand_camera", "pos": "0 0 0", "quat": "0 1 0 0",
                                             "fovy": fmt([HAND_CAMERA_FOVY])})

    base = ET.SubElement(worldbody, "body", {"name": "base", "pos": "0 0 0"})
    fill(base, "base")
    missing = [j for j in ARM_JOINTS if j not in limits]
    if missing:
        raise SystemExit(f"{urdf_path}: the arm joints {missing} are missing or have no limits")
    return limits


def phone_xml(worldbody: ET.Element, asset: ET.Element):
    length, width, thick = PHONE_SIZE
    sw, sh = SCREEN_PX[0] * PIXEL_PITCH / 2, SCREEN_PX[1] * PIXEL_PITCH / 2  # screen half sizes
    # Phone body frame: origin at the centre of the phone's top face; x = screen right (the robot's
    # -y), y = screen up (the robot's +x), z = out of the screen.
    phone = ET.SubElement(worldbody, "body", {"name": "phone", "pos": fmt([*PHONE_CENTER_XY, TABLE_TOP_Z + thick]),
                                              "quat": fmt(matrix_to_quat([[0, 1, 0], [-1, 0, 0], [0, 0, 1]]))})
    dark = "0.08 0.08 0.09 1"
    g = SCREEN_GLASS
    ET.SubElement(phone, "geom", {"name": "phone_body", "type": "box", "pos": fmt([0, 0, -(thick + g) / 2]),
                                  "size": fmt([width / 2, length / 2, (thick - g) / 2]), "rgba": dark,
                                  "contype": "0", "conaffinity": "1"})
    # The front is flush: the glass over the display and a bezel around it, both SCREEN_GLASS thick.
    # Only the glass is touch-sensitive (it collides with the stylus tip through the contact pair only);
    # it is thick enough that a pressed tip never reaches the body beneath.
    ET.SubElement(phone, "geom", {"name": "screen", "type": "box", "size": fmt([sw, sh, g / 2]),
                                  "pos": fmt([0, 0, -g / 2]), "group": "3", "rgba": "0.2 0.2 0.2 0.3",
                                  "contype": "0", "conaffinity": "0"})
    bx, by = (width / 2 - sw) / 2, (length / 2 - sh) / 2  # bezel half widths
    bezels = [("bezel_top", (0, sh + by), (width / 2, by)), ("bezel_bottom", (0, -sh - by), (width / 2, by)),
              ("bezel_right", (sw + bx, 0), (bx, sh)), ("bezel_left", (-sw - bx, 0), (bx, sh))]
    for name, pos, size in bezels:
        ET.SubElement(phone, "geom", {"name": name, "type": "box", "pos": fmt([*pos, -g / 2]),
                                      "size": fmt([*size, g / 2]), "rgba": dark, "contype": "0", "conaffinity": "1"})
    # What is seen: a flat mesh just above the glass whose texture coordinates put pixel (0, 0) of
    # the screen texture at the top-left corner (screen x right, y down): no mapping left to guessing.
    top, bottom = 0.00002, -0.0002
    verts = [(-sw, sh, top), (sw, sh, top), (sw, -sh, top), (-sw, -sh, top),
             (-sw, sh, bottom), (sw, sh, bottom), (sw, -sh, bottom), (-sw, -sh, bottom)]
    uv = [(0, 0), (1, 0), (1, 1), (0, 1)] * 2
    faces = [(0, 3, 2), (0, 2, 1), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5),
             (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    normals = [(0, 0, 1)] * 4 + [(0, 0, -1)] * 4
    ET.SubElement(asset, "mesh", {"name": "screen_mesh", "vertex": fmt([c for v in verts for c in v]),
                                  "texcoord": fmt([c for t in uv for c in t]),
                                  "normal": fmt([c for n in normals for c in n]),
                                  "face": " ".join(str(i) for f in faces for i in f)})
    ET.SubElement(phone, "geom", {"name": "screen_display", "type": "mesh", "mesh": "screen_mesh",
                                  "material": "screen", "contype": "0", "conaffinity": "0", "mass": "0"})
    ET.SubElement(phone, "site", {"name": "screen_center", "pos": "0 0 0", "size": "0.001", "group": "4"})


def make_scene(urdf_path: Path) -> str:
    root = ET.Element("mujoco", {"model": "baxter2048"})
    root.append(ET.Comment(" Generated by scripts/make_scene.py from urdf/baxter_right_arm.urdf: edit those, "
                           "not this file. "))
    ET.SubElement(root, "compiler", {"angle": "radian", "inertiafromgeom": "false", "boundmass": "1e-6",
                                     "boundinertia": "1e-10"})
    ET.SubElement(root, "option", {"timestep": "0.002", "integrator": "Euler", "cone": "elliptic"})
    ET.SubElement(root, "size", {"nconmax": "200", "njmax": "600", "nstack": "1000000"})
    vis = ET.SubElement(root, "visual")
    ET.SubElement(vis, "global", {"offwidth": str(OFFSCREEN[0]), "offheight": str(OFFSCREEN[1]), "fovy": "45"})
    ET.SubElement(vis, "quality", {"shadowsize": "1024", "offsamples": "4"})
    ET.SubElement(vis, "headlight", {"ambient": "0.25 0.25 0.25", "diffuse": "0.35 0.35 0.35",
                                     "specular": "0.05 0.05 0.05"})
    ET.SubElement(vis, "map", {"znear": "0.005", "zfar": "20"})
    custom = ET.SubElement(root, "custom")
    # Read by cpp/sim/gravity_compensation.cpp: this model's arm is gravity-compensated like Baxter's.
    ET.SubElement(custom, "numeric", {"name": "gravity_compensation", "data": "1"})
    ET.SubElement(custom, "numeric", {"name": "screen_pixel_pitch", "data": fmt([PIXEL_PITCH])})

    asset = ET.SubElement(root, "asset")
    page = "0.98 0.973 0.937"  # the game's page colour, until the first game is drawn
    ET.SubElement(asset, "texture", {"name": "screen", "type": "2d", "builtin": "flat", "width": str(SCREEN_PX[0]),
                                     "height": str(SCREEN_PX[1]), "rgb1": page, "rgb2": page})
    # The display is lit from within: mostly emission, little reflected light.
    ET.SubElement(asset, "material", {"name": "screen", "texture": "screen", "emission": "0.75", "specular": "0.02",
                                      "shininess": "0.1", "rgba": "1 1 1 1"})
    ET.SubElement(asset, "texture", {"name": "floor", "type": "2d", "builtin": "checker", "width": "256",
                                     "height": "256", "rgb1": "0.42 0.44 0.47", "rgb2": "0.36 0.38 0.41"})
    ET.SubElement(asset, "material", {"name": "floor", "texture": "floor", "texrepeat": "6 6", "specular": "0.05"})
    ET.SubElement(asset, "material", {"name": "table", "rgba": "0.62 0.50 0.38 1", "specular": "0.05"})

    wb = ET.SubElement(root, "worldbody")
    ET.SubElement(wb, "light", {"name": "ceiling", "pos": "0.6 -0.3 1.8", "dir": "0 0 -1", "directional": "false",
                                "diffuse": "0.45 0.45 0.45", "specular": "0.1 0.1 0.1", "castshadow": "false",
                                "cutoff": "60"})
    ET.SubElement(wb, "geom", {"name": "floor", "type": "plane", "size": "3 3 0.1", "pos": "0 0 -0.93",
                               "material": "floor", "contype": "0", "conaffinity": "1"})
    tx, ty = TABLE_CENTER
    ET.SubElement(wb, "geom", {"name": "table", "type": "box", "size": "0.4 0.5 0.02",
                               "pos": fmt([tx, ty, TABLE_TOP_Z - 0.02]), "material": "table",
                               "contype": "0", "conaffinity": "1"})
    for k, (lx, ly) in enumerate([(-0.37, -0.47), (-0.37, 0.47), (0.37, -0.47), (0.37, 0.47)]):
        h = (TABLE_TOP_Z - 0.04 + 0.93) / 2
        ET.SubElement(wb, "geom", {"name": f"table_leg{k}", "type": "box", "size": fmt([0.02, 0.02, h]),
                                   "pos": fmt([tx + lx, ty + ly, -0.93 + h]), "material": "table",
                                   "contype": "0", "conaffinity": "0"})
    # Third-person camera for videos: in front of the robot and to its right, looking at the arm and phone.
    ET.SubElement(wb, "camera", {"name": "overview", "mode": "targetbody", "target": "phone",
                                 "pos": "1.3 -0.95 0.3", "fovy": "45"})
    ET.SubElement(wb, "camera", {"name": "phone_top", "pos": fmt([*PHONE_CENTER_XY, TABLE_TOP_Z + 0.45]),
                                 "quat": fmt(matrix_to_quat([[0, 1, 0], [-1, 0, 0], [0, 0, 1]])), "fovy": "30"})
    phone_xml(wb, asset)
    limits = build_robot(urdf_path, wb)

    contact = ET.SubElement(root, "contact")
    # Soft rubber tip on glass. A MuJoCo soft contact follows the reference r'' = (1 - d) a0 - b r' - k r
    # (r: penetration, a0: the unconstrained acceleration), so a low impedance d = 0.1 leaves the arm's
    # inertia as it is and the contact acts as a spring-damper; its static stiffness k / ((1 - d) A)
    # scales with the inverse effective mass A at the tip, so (k, b) = (702, 53) was calibrated over
    # the screen (measured: 0.99 N at 0.99 mm indentation, peak 1.04 N on a 10 mm/s approach, no
    # bounce; tests/python/test_sim.py::test_tip_is_soft checks it). Elliptic cones keep the normal
    # force on its own constraint row.
    ET.SubElement(contact, "pair", {"name": "stylus_on_screen", "geom1": "stylus_tip_geom", "geom2": "screen",
                                    "condim": "3", "friction": "0.3 0.3", "solref": "-702 -53",
                                    "solimp": "0.1 0.1 0.001 0.5 2"})
    act = ET.SubElement(root, "actuator")
    for j in ARM_JOINTS:
        lo, hi, effort = limits[j]
        # Position servo with velocity damping: force = kp (ctrl - q) - kv qdot, clamped to the effort limit.
        ET.SubElement(act, "general", {"name": j, "joint": j, "ctrllimited": "true", "ctrlrange": fmt([lo, hi]),
                                       "forcelimited": "true", "forcerange": fmt([-effort, effort]),
                                       "gaintype": "fixed", "gainprm": fmt([KP[j]]), "biastype": "affine",
                                       "biasprm": fmt([0, -KP[j], -KV[j]])})
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--urdf", type=Path, default=ROOT / "urdf" / "baxter_right_arm.urdf")
    ap.add_argument("--out", type=Path, default=ROOT / "urdf" / "scene.xml")
    args = ap.parse_args()
    args.out.write_text(make_scene(args.urdf))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
