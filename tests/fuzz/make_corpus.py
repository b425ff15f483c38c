#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/<harness>/ (committed; run
again to regenerate: the output is deterministic). Every seed is made here,
from nothing: no third-party data. Each is a few hundred bytes at most,
except the reference rig (examples/rigs/reference.yaml, this project's).
The files named regress_* are inputs the fuzzers found (a bug each, fixed):
kept by hand, not written here."""
import os
import random
import shutil
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "corpus")


def put(harness, name, data):
    d = os.path.join(ROOT, harness)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def png(width, height, colour_type, rows, bit_depth=8):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def images():
    put("fuzz_image_io", "grey_4x3.pgm", b"P5\n4 3\n255\n" + bytes(range(0, 240, 20)))
    put("fuzz_image_io", "comment.pgm", b"P5\n# a comment\n2 2\n15\n" + bytes([0, 5, 10, 15]))
    put("fuzz_image_io", "rgb_2x2.ppm", b"P6 2 2 255\n" + bytes([255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255]))
    put("fuzz_image_io", "grey16_2x1.pgm", b"P5\n2 1\n65535\n" + bytes([0x12, 0x34, 0xFF, 0x00]))
    put("fuzz_image_io", "grey_3x2.png", png(3, 2, 0, [[0, 128, 255], [10, 20, 30]]))
    put("fuzz_image_io", "rgb_2x2.png", png(2, 2, 2, [[255, 0, 0, 0, 255, 0], [0, 0, 255, 9, 9, 9]]))
    put("fuzz_image_io", "rgba_1x2.png", png(1, 2, 6, [[1, 2, 3, 4], [250, 251, 252, 253]]))
    put("fuzz_image_io", "grey16_2x2.png", png(2, 2, 0, [[0, 1, 2, 3], [255, 255, 0, 0]], bit_depth=16))


def pfm(w, h, values, little=True, scale="-1"):
    fmt = "<" if little else ">"
    return ("Pf\n%d %d\n%s\n" % (w, h, scale)).encode() + b"".join(struct.pack(fmt + "f", v) for v in values)


def pfms():
    nan, inf = float("nan"), float("inf")
    put("fuzz_pfm", "le_3x2.pfm", pfm(3, 2, [0.0, 1.5, nan, -1.0, 2047.9, inf]))
    put("fuzz_pfm", "be_2x2.pfm", pfm(2, 2, [0.25, 0.5, 0.75, 1.0], little=False, scale="1.0"))
    put("fuzz_pfm", "one.pfm", pfm(1, 1, [3.0], scale="-0.5"))
    put("fuzz_pfm", "spaces.pfm", b"Pf  2\t1\r\n-1.0\n" + struct.pack("<2f", 7.0, -0.0))
    put("fuzz_pfm", "colour.pfm", b"PF\n1 1\n-1\n" + struct.pack("<3f", 1, 2, 3))


CAMERA = """  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [461.629, 460.152, 362.68, 246.049]
  distortion_coeffs: [-0.0123, 0.0045, -0.00081, 0.00012]
  resolution: [752, 480]
"""


def rigs():
    os.makedirs(os.path.join(ROOT, "fuzz_rig"), exist_ok=True)
    shutil.copy(os.path.join(HERE, "..", "..", "examples", "rigs", "reference.yaml"),
                os.path.join(ROOT, "fuzz_rig", "reference.yaml"))
    put("fuzz_rig", "camchain.yaml", "cam0:\n" + CAMERA + "  rostopic: /cam0/image_raw\ncam1:\n  T_cn_cnm1:\n"
        "  - [1.0, 0.0, 0.0, 0.0004]\n  - [0.0, 1.0, 0.0, -0.0003]\n  - [0.0, 0.0, 1.0, 0.2]\n"
        "  - [0.0, 0.0, 0.0, 1.0]\n" + CAMERA)
    ident = "  - [1.0, 0.0, 0.0, 0.0]\n  - [0.0, 1.0, 0.0, 0.0]\n  - [0.0, 0.0, 1.0, %s]\n  - [0.0, 0.0, 0.0, 1.0]\n"
    put("fuzz_rig", "imucam.yaml", "%YAML:1.0\ncam0:\n  T_cam_imu:\n" + ident.replace("  -", "    -") % "0.0" + CAMERA +
        "cam1:\n  T_cam_imu:\n" + ident.replace("  -", "    -") % "0.2" + CAMERA + "  timeshift_cam_imu: 0.001\n")
    put("fuzz_rig", "rig_section.yaml", "cam0:\n" + CAMERA + "cam1:\n  T_cn_cnm1:\n" + ident % "0.2" + CAMERA +
        "beeline:\n  R_body_cam0:\n  - [0.0, 0.0, 1.0]\n  - [-1.0, 0.0, 0.0]\n  - [0.0, -1.0, 0.0]\n"
        "  remap: {cols: 64, rows: 32, psi_min_deg: -90.0, psi_max_deg: 90.0, r_max: 2.5}\n"
        "  matcher: {disparities: 8, window: 5}\nother_tool: {a: 1, b: [x, y]}\n")


def basalt():
    cam = ('{"camera_type": "kb4", "intrinsics": {"fx": 286.75, "fy": 286.5, "cx": 423.25, "cy": 401.75, '
           '"k1": -0.0071, "k2": 0.0452, "k3": -0.0431, "k4": 0.0084}}')
    pose = '{"px": %s, "py": 0.0, "pz": 0.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}'
    doc = ('{"value0": {"T_imu_cam": [%s, %s], "intrinsics": [%s, %s], "resolution": [[848, 800], [848, 800]], '
           '"imu_update_rate": 200.0, "vignette": []}}') % (pose % "0.0", pose % "-0.2", cam, cam)
    put("fuzz_basalt", "calibration.json", doc)
    put("fuzz_basalt", "ds.json", doc.replace('"kb4"', '"ds"', 1))
    put("fuzz_basalt", "empty.json", '{"value0": {}}')


def opencv():
    yml = ("%YAML:1.0\n---\nimage_width: 1280\nimage_height: 960\nK: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
           "   dt: d\n   data: [ 3.2025e+02, 0., 6.415e+02, 0., 3.1975e+02, 4.7825e+02, 0., 0., 1. ]\n"
           "D: !!opencv-matrix\n   rows: 4\n   cols: 1\n   dt: d\n   data: [ 2.13e-02, -5.7e-03, 8.1e-04, -1.1e-04 ]\n")
    put("fuzz_opencv_fisheye", "fisheye.yml", yml)
    put("fuzz_opencv_fisheye", "stereo.yml", yml.replace("K:", "K1:").replace("D:", "D1:"))
    xml = ('<?xml version="1.0"?>\n<opencv_storage>\n<image_width>1280</image_width>\n<image_height>960</image_height>\n'
           '<camera_matrix type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt>\n'
           '<data>320.25 0. 641.5 0. 319.75 478.25 0. 0. 1.</data></camera_matrix>\n'
           '<distortion_coefficients type_id="opencv-matrix"><rows>1</rows><cols>4</cols><dt>d</dt>\n'
           '<data>0.0213 -0.0057 0.00081 -0.00011</data></distortion_coefficients>\n'
           '<distortion_model>"fisheye"</distortion_model>\n</opencv_storage>\n')
    put("fuzz_opencv_fisheye", "fisheye.xml", xml)
    ros = ("image_width: 640\nimage_height: 480\ncamera_name: cam\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
           "  data: [300.0, 0.0, 320.0, 0.0, 300.0, 240.0, 0.0, 0.0, 1.0]\ndistortion_model: equidistant\n"
           "distortion_coefficients:\n  rows: 1\n  cols: 4\n  data: [0.01, -0.002, 0.0003, 0.0]\n")
    put("fuzz_opencv_fisheye", "camera_info.yaml", ros)


def kernels():
    # The kernel harnesses read their parameters and pixels from the bytes
    # (FuzzedDataProvider): seeds of a few sizes, random and constant.
    rng = random.Random(20240610)
    for harness in ("fuzz_remap", "fuzz_scharr", "fuzz_sad", "fuzz_plane_fit"):
        for n in (16, 200, 1500, 4000):
            put(harness, "random_%d" % n, bytes(rng.randrange(256) for _ in range(n)))
        put(harness, "zeros_600", bytes(600))
        put(harness, "ones_600", b"\xff" * 600)


if __name__ == "__main__":
    images()
    pfms()
    rigs()
    basalt()
    opencv()
    kernels()
