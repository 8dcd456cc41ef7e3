#include "protocol/format_error.hpp"
#include "protocol/mesh/mesh_file.hpp"
#include "protocol/mesh/obj_mesh.hpp"
#include "protocol/mesh/ply_mesh.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

using namespace emalive::protocol;

namespace {
Mesh tetrahedron(bool normals) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1.5f, 0, 0}, {0, 2.25f, 0}, {0, 0, -3.125f}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  if (normals) m.normals = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0.6f, 0.8f, 0}};
  return m;
}
void expectSame(const Mesh& a, const Mesh& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.triangles, b.triangles);
}
template <class F>
void expectError(F f, const std::string& what) {
  try {
    f();
    FAIL() << "expected FormatError about " << what;
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(MeshIo, PlyRoundTripsInEveryEncoding) {
  for (bool normals : {false, true})
    for (PlyEncoding enc : {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian,
                            PlyEncoding::BinaryBigEndian})
      expectSame(readPly(writePly(tetrahedron(normals), enc)), tetrahedron(normals));
}

TEST(MeshIo, ObjRoundTrips) {
  expectSame(readObj(writeObj(tetrahedron(true))), tetrahedron(true));
  expectSame(readObj(writeObj(tetrahedron(false))), tetrahedron(false));
}

TEST(MeshIo, ObjCornersPolygonsAndNegativeIndices) {
  const std::string obj =
      "# quad and a triangle\r\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\n"
      "vt 0 0\nvn 0 0 1\ns off\nf 1/1/1 2/1/1 3//1 4//1\nf -4 -3 -1\n";
  const Mesh m = readObj(obj);
  ASSERT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<std::uint32_t, 3>{0, 1, 3}));
  ASSERT_EQ(m.normals.size(), 4u);
  EXPECT_EQ(m.normals[3], (std::array<float, 3>{0, 0, 1}));
}

TEST(MeshIo, ObjErrorsNameTheLine) {
  expectError([] { readObj("v 0 0 0\nv 1 0 0\nv 0 1 x\n", "a.obj"); }, "a.obj line 3");
  expectError([] { readObj("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "a.obj"); }, "line 3");
  expectError([] { readObj("v 0 0 0\nf 1 1\n", "a.obj"); }, "at least 3 corners");
  expectError([] { readObj("v 0 0 0\nv 0 0 0\nv 0 0 0\nf 0 1 2\n", "a.obj"); }, "non-zero");
  expectError([] { readObj("bogus 1 2\n", "a.obj"); }, "'bogus'");
  expectError([] { readObj("v 1e39 0 0\n", "a.obj"); }, "finite");
}

TEST(MeshIo, PlyPolygonsOtherPropertiesAndElementsAreHandled) {
  const std::string ply =
      "ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty double x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 1\nproperty list uchar uint vertex_index\n"
      "property int flags\nelement edge 1\nproperty int a\nproperty int b\nend_header\n"
      "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 0\n4 0 1 2 3 7\n0 1\n";
  const Mesh m = readPly(ply);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_TRUE(m.normals.empty());
}

TEST(MeshIo, PlyErrorsNameLineOrOffset) {
  const std::string good = writePly(tetrahedron(false), PlyEncoding::BinaryLittleEndian);
  // Truncated binary body: the offset of the missing value.
  expectError([&] { readPly(good.substr(0, good.size() - 2), "t.ply"); }, "t.ply at byte");
  // Index out of range in a binary face.
  std::string bad = good;
  bad[bad.size() - 4] = 9;
  expectError([&] { readPly(bad, "t.ply"); }, "vertex index below 4");
  expectError([] { readPly("ply\nformat ascii 2.0\nend_header\n", "t.ply"); }, "line 2");
  expectError([] { readPly("plx\n", "t.ply"); }, "'ply'");
  expectError([] { readPly("ply\nformat ascii 1.0\nelement vertex 99999999\nproperty float x\nend_header\n", "t.ply"); },
              "element count");
  expectError([] { readPly("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                           "property float z\nend_header\n1 2\n", "t.ply"); },
              "line 8");
  expectError([] { readPly("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "t.ply"); },
              "x, y and z");
  std::string two = "ply\nformat binary_little_endian 1.0\nelement face 1\n"
                    "property list uchar int vertex_indices\nend_header\n";
  two += '\x02';
  two += '\x00';
  expectError([&] { readPly(two, "t.ply"); }, "at least 3 vertices");
}

TEST(MeshIo, FilesByExtension) {
  emalive::test::TempDir dir;
  writeMeshFile(dir / "a.PLY", tetrahedron(true));
  writeMeshFile(dir / "b.obj", tetrahedron(false));
  expectSame(readMeshFile(dir / "a.PLY"), tetrahedron(true));
  expectSame(readMeshFile(dir / "b.obj"), tetrahedron(false));
  expectError([&] { readMeshFile(dir / "c.stl"); }, ".obj or .ply");
  expectError([&] { readMeshFile(dir / "missing.ply"); }, "cannot open");
}
