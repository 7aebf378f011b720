#!/usr/bin/python3
"""Unit tests of fsip.py (the Python protocol codec) and of the two Python participants' models.

    /usr/bin/python3 tests/participants/test_fsip.py -v
"""

import math
import struct
import sys
import unittest
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.dont_write_bytecode = True  # keep the source folder clean
sys.path.insert(0, str(HERE))
import fsip  # noqa: E402
import fake_fluid  # noqa: E402
import python_structure  # noqa: E402


def frame_bytes(mtype, payload, window=0, magic=b"FSIP", version=3, size=None):
    size = len(payload) if size is None else size
    return struct.pack("<4sHHQQ", magic, version, mtype, window, size) + payload


class FrameTest(unittest.TestCase):
    def test_header_layout(self):
        b = fsip.encode_frame(fsip.MessageType.StructureAdvance, 7, b"abc")
        self.assertEqual(b, frame_bytes(20, b"abc", window=7))

    def test_header_checks(self):
        ok = frame_bytes(40, b"")
        self.assertEqual(fsip.decode_frame(ok, "x").type, fsip.MessageType.Stop)
        for bad, what in [(ok[:23], "header truncated"),
                          (frame_bytes(40, b"", magic=b"FSIQ"), "field magic"),
                          (frame_bytes(40, b"", version=1), "field version is 1"),
                          (frame_bytes(5, b""), "field type 5"),
                          (frame_bytes(40, b"", size=1), "payload_size says 1"),
                          (frame_bytes(40, b"", size=(256 << 20) + 1), "exceeds the limit")]:
            with self.assertRaisesRegex(fsip.ProtocolError, what):
                fsip.decode_frame(bad, "x")


class FieldTest(unittest.TestCase):
    def test_roundtrip(self):
        w = fsip.Writer("M")
        w.u32(4000000000)
        w.i64(-5)
        w.f64(1.5, "x")
        w.str("h\u00e9")
        w.f64s([1.0, 2.0], "a")
        w.i32s([-1, 3])
        r = fsip.Reader(w.bytes(), "M")
        self.assertEqual(r.u32("a"), 4000000000)
        self.assertEqual(r.i64("b"), -5)
        self.assertEqual(r.f64("c"), 1.5)
        self.assertEqual(r.str("d"), "h\u00e9")
        np.testing.assert_array_equal(r.f64s("e", 2), [1.0, 2.0])
        np.testing.assert_array_equal(r.i32s("f", 2), [-1, 3])
        r.finish()

    def test_reader_checks(self):
        nan = struct.pack("<Q", 2) + struct.pack("<2d", 1.0, math.nan)
        with self.assertRaisesRegex(fsip.ProtocolError, r"message M: field p\[1\] is not finite"):
            fsip.Reader(nan, "M").f64s("p")
        with self.assertRaisesRegex(fsip.ProtocolError, "expected 3 .as announced"):
            fsip.Reader(nan, "M").f64s("p", 3)
        with self.assertRaisesRegex(fsip.ProtocolError, "field p truncated"):
            fsip.Reader(nan[:-1], "M").f64s("p")
        with self.assertRaisesRegex(fsip.ProtocolError, "more than the limit"):
            fsip.Reader(struct.pack("<Q", (32 << 20) + 1), "M").f64s("p")
        with self.assertRaisesRegex(fsip.ProtocolError, "longer than the limit"):
            fsip.Reader(struct.pack("<I", 4097) + b"x" * 4097, "M").str("s")
        with self.assertRaisesRegex(fsip.ProtocolError, "field s is not UTF-8"):
            fsip.Reader(struct.pack("<I", 1) + b"\xff", "M").str("s")
        with self.assertRaisesRegex(fsip.ProtocolError, "1 unexpected trailing bytes"):
            r = fsip.Reader(struct.pack("<I", 1) + b"\x00", "M")
            r.u32("a")
            r.finish()
        with self.assertRaisesRegex(fsip.ProtocolError, "field x is not finite"):
            fsip.Reader(struct.pack("<d", math.inf), "M").f64("x")

    def test_reason_truncated_to_limit(self):
        f = fsip.decode_frame(fsip.encode_reason(fsip.MessageType.Failed, 0, "\u00e9" * 3000), "x")
        s = fsip.decode_reason(f)
        self.assertEqual(s, "\u00e9" * 2048)


class MessageTest(unittest.TestCase):
    def test_structure_messages(self):
        h = fsip.StructureHello("s", np.array([0.0, 0, 1, 0]), np.array([0, 1]), np.array([0]),
                                ["b"], np.array([1.0]))
        d = fsip.decode_structure_hello(fsip.decode_frame(h.encode(), "x"))
        self.assertEqual((d.solver, d.beam_names, d.node_count()), ("s", ["b"], 2))
        bad = fsip.StructureHello("s", np.array([0.0, 0, 1, 0]), np.array([0, 2]),
                                  np.array([0]), ["b"], np.array([1.0]))
        with self.assertRaisesRegex(fsip.ProtocolError, r"elements\[1\] = 2 is not a node"):
            fsip.decode_structure_hello(fsip.decode_frame(bad.encode(), "x"))
        r = fsip.StructureResult(3, np.zeros(6), np.ones(6), np.zeros(6), 2.0, 0.1)
        d = fsip.decode_structure_result(fsip.decode_frame(r.encode(), "x"), 2)
        self.assertEqual((d.window, d.energy), (3, 2.0))
        with self.assertRaisesRegex(fsip.ProtocolError, "expected 9"):
            fsip.decode_structure_result(fsip.decode_frame(r.encode(), "x"), 3)
        a = fsip.StructureAdvance(1, 1e-4, np.zeros(6))
        self.assertEqual(fsip.decode_structure_advance(fsip.decode_frame(a.encode(), "x"), 2).dt,
                         1e-4)
        with self.assertRaisesRegex(fsip.ProtocolError, "expected a StructureAdvance"):
            fsip.decode_structure_advance(fsip.decode_frame(r.encode(), "x"), 2)

    def test_fluid_messages(self):
        h = fsip.FluidHello("f", 0.004, 0.004, 1e-4, 10, np.zeros(4), np.array([1.0, 0, 0, 1]),
                            np.array([0.004, 0.0]))
        self.assertEqual(fsip.decode_fluid_hello(fsip.decode_frame(h.encode(), "x")).count(), 2)
        h.normals = np.array([1.0, 0, 0, 2])
        with self.assertRaisesRegex(fsip.ProtocolError, r"normals\[1\] is not a unit vector"):
            fsip.decode_fluid_hello(fsip.decode_frame(h.encode(), "x"))
        w = fsip.Welcome(1e-4, 5, 20)
        self.assertEqual(fsip.decode_welcome(fsip.decode_frame(w.encode(), "x")), w)
        w.start_window = 20  # must lie inside the run
        with self.assertRaisesRegex(fsip.ProtocolError, "field start_window 20"):
            fsip.decode_welcome(fsip.decode_frame(w.encode(), "x"))
        res = fsip.FluidResult(0, np.array([1.0, 0.0]), 1.0, 2.0, 0.0)
        self.assertEqual(fsip.decode_fluid_result(fsip.decode_frame(res.encode(), "x"), 2)
                         .force_y, 2.0)


class CaseTest(unittest.TestCase):
    def test_overrides(self):
        doc = {"fluid": {"l0": 0.004}, "probe": [{"name": "a"}]}
        fsip.apply_override(doc, "fluid.l0=0.005")
        fsip.apply_override(doc, "probe.0.radius=0.01")
        fsip.apply_override(doc, "structure.solver=modal")
        fsip.apply_override(doc, "gravity=[0.0, -1.0]")
        self.assertEqual(doc["fluid"]["l0"], 0.005)
        self.assertEqual(doc["probe"][0]["radius"], 0.01)
        self.assertEqual(doc["structure"]["solver"], "modal")
        self.assertEqual(doc["gravity"], [0.0, -1.0])
        with self.assertRaises(fsip.FsipError):
            fsip.apply_override(doc, "probe.3.radius=1")

    def test_outward_normal(self):
        doc = {"beam": [{"start": [0, 0], "end": [0, 1], "thickness": 0.01,
                         "youngs_modulus": 1e9, "density": 1000.0, "fluid_side": "right"},
                        {"start": [0, 0], "end": [1, 0], "thickness": 0.01,
                         "youngs_modulus": 1e9, "density": 1000.0}]}
        b = fsip.beams(doc)
        np.testing.assert_allclose(b[0].outward_normal(), [-1, 0])
        np.testing.assert_allclose(b[1].outward_normal(), [0, -1])
        self.assertEqual([x.name for x in b], ["beam0", "beam1"])


class ModelTest(unittest.TestCase):
    def beam(self, **kw):
        d = dict(start=[0.0, 0.0], end=[0.3, 0.4], thickness=0.004, youngs_modulus=40e9,
                 density=1800.0, elements=20)
        d.update(kw)
        return fsip.beams({"beam": [d]})[0]

    def test_fake_fluid_particles(self):
        b = self.beam(end=[0.0, 0.5082], fluid_side="right")
        pos, nrm, lng = fake_fluid.particles([b], 0.004, 0.0)
        self.assertEqual(len(lng), 2 * 128)
        self.assertAlmostEqual(lng.sum(), 0.5082, places=12)
        np.testing.assert_allclose(pos[128], pos[0] + 0.004 * np.array([-1.0, 0.0]))
        np.testing.assert_allclose(pos[0], [0.0, 0.002])

    def test_static_uniform_load(self):
        """Pinned-pinned, inclined: K u = f gives 5 q L^4 / (384 EI) at midspan."""
        b = self.beam()
        m = python_structure.FrameModel([b])
        q, L, n = 100.0, b.length(), b.elements
        f = np.zeros(3 * m.node_count())
        h = L / n
        out = b.outward_normal()
        for e in range(n):  # consistent loads of a uniform line load q (along outward)
            for node, sign in ((e, 1), (e + 1, -1)):
                f[3 * node:3 * node + 2] += q * h / 2 * out
                f[3 * node + 2] += sign * q * h * h / 12 * (out @ [-b.tangent()[1],
                                                                   b.tangent()[0]])
        fr = m.free
        u = np.zeros_like(f)
        u[fr] = np.linalg.solve(m.K[np.ix_(fr, fr)], f[fr])
        ei = b.youngs_modulus * b.thickness**3 / 12
        self.assertAlmostEqual(m.displacement_at(u, 0, 0.5) @ out / (5 * q * L**4 / (384 * ei)),
                               1.0, places=6)

    def test_first_frequency(self):
        """Pinned-pinned: f1 = (pi / L)^2 sqrt(EI / rho A) / (2 pi)."""
        b = self.beam(elements=40)
        m = python_structure.FrameModel([b])
        fr = m.free
        w2 = np.linalg.eigvals(np.linalg.solve(m.M[np.ix_(fr, fr)], m.K[np.ix_(fr, fr)]))
        f1 = math.sqrt(min(w2.real)) / (2 * math.pi)
        ei, rho_a = b.youngs_modulus * b.thickness**3 / 12, b.density * b.thickness
        exact = (math.pi / b.length())**2 * math.sqrt(ei / rho_a) / (2 * math.pi)
        self.assertAlmostEqual(f1 / exact, 1.0, places=5)


if __name__ == "__main__":
    unittest.main()
