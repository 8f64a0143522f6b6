#include <gtest/gtest.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "io/mesh_io.h"
#include "io/ply_export.h"
#include "support/test_support.h"
#include "synth/shapes.h"

using namespace relume;
namespace fs = std::filesystem;

TEST(MeshIo, ReadsTheBunnyAndComputesNormals) {
    auto m = io::loadMesh(test::dataPath("meshes/bunny/bun_zipper_res4.ply"));
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m->mesh.vertexCount(), 453u);  // the file's vertices, no reader-made copies
    EXPECT_GT(m->mesh.triangles.size(), 800u);
    EXPECT_FALSE(m->report.normalsFromFile);
    for (const auto& n : m->mesh.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-4f);
}

TEST(MeshIo, ReadsObj) {
    auto m = io::loadMesh(test::dataPath("meshes/armadillo/armadillo.obj"));
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_GT(m->mesh.vertexCount(), 40000u);
}

TEST(MeshIo, AreaWeightedNormalsOfASphere) {
    // Normals computed from faces agree with the exact sphere normals.
    auto mesh = synth::makeIcosphere(3);
    const auto exact = mesh.normals;
    model::computeAreaWeightedNormals(mesh);
    for (std::size_t i = 0; i < exact.size(); ++i) EXPECT_GT(mesh.normals[i].dot(exact[i]), 0.999f);
}

TEST(MeshIo, OffAndStlAndNormalsFromFile) {
    test::TempDir dir;
    OpenMesh::TriMesh_ArrayKernelT<> om;
    auto a = om.add_vertex({0, 0, 0}), b = om.add_vertex({1, 0, 0}), c = om.add_vertex({0, 1, 0}),
         d = om.add_vertex({1, 1, 0.2f});
    om.add_face(a, b, c);
    om.add_face(b, d, c);
    ASSERT_TRUE(OpenMesh::IO::write_mesh(om, (dir / "m.off").string()));
    ASSERT_TRUE(OpenMesh::IO::write_mesh(om, (dir / "m.stl").string()));
    for (const char* f : {"m.off", "m.stl"}) {
        auto m = io::loadMesh(dir / f);
        ASSERT_TRUE(m) << f << ": " << m.error().message;
        EXPECT_EQ(m->mesh.triangles.size(), 2u) << f;
    }
    // Our PLY writer keeps normals; reading back takes them from the file.
    auto sphere = synth::makeIcosphere(2);
    ASSERT_TRUE(io::writeMeshPly(dir / "s.ply", sphere));
    auto back = io::loadMesh(dir / "s.ply");
    ASSERT_TRUE(back);
    EXPECT_TRUE(back->report.normalsFromFile);
    EXPECT_EQ(back->mesh.vertexCount(), sphere.vertexCount());
}

TEST(MeshIo, ReportsDegenerateFacesAndUnreferencedVertices) {
    test::TempDir dir;
    test::writeText(dir / "d.ply",
                    "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
                    "0 0 0\n1 0 0\n0 1 0\n2 0 0\n5 5 5\n3 0 1 2\n3 1 0 3\n");
    auto m = io::loadMesh(dir / "d.ply");
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m->report.degenerateFaces, 1u);
    EXPECT_EQ(m->report.unreferencedVertices, 1u);
    EXPECT_EQ(m->report.notes().size(), 3u);
}

TEST(MeshIo, BadMeshesGiveClearErrors) {
    test::TempDir dir;
    auto expectError = [&](const fs::path& p, const std::string& needle) {
        auto m = io::loadMesh(p);
        ASSERT_FALSE(m) << p;
        EXPECT_NE(m.error().message.find(needle), std::string::npos) << m.error().message;
        EXPECT_NE(m.error().message.find(p.filename().string()), std::string::npos);
    };
    expectError(dir / "absent.ply", "file not found");
    test::writeText(dir / "empty.ply", "");
    expectError(dir / "empty.ply", "empty");
    auto withNan = synth::makeIcosphere(1);
    withNan.positions[3].y() = std::nanf("");
    ASSERT_TRUE(io::writeMeshPly(dir / "nan.ply", withNan));
    expectError(dir / "nan.ply", "non-finite");
    test::writeText(dir / "points.ply",
                    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "end_header\n0 0 0\n1 0 0\n0 1 0\n");
    expectError(dir / "points.ply", "no faces");
    const std::string bunny = test::readText(test::dataPath("meshes/bunny/bun_zipper_res4.ply"));
    test::writeText(dir / "truncated.ply", bunny.substr(0, bunny.size() / 3));
    auto truncated = io::loadMesh(dir / "truncated.ply");
    EXPECT_FALSE(truncated) << "a truncated PLY must not load";
    test::writeText(dir / "garbage.ply", "this is not a mesh at all\n");
    EXPECT_FALSE(io::loadMesh(dir / "garbage.ply"));
    test::writeText(dir / "m.xyz", "1 2 3\n");
    expectError(dir / "m.xyz", "unsupported");
}

// Hostile headers and indices (issue "Reliability": found by trying): refused before any memory is
// reserved for them, with the number that is wrong.
TEST(MeshIo, AHeaderClaimingABillionVerticesOrAFaceNamingNoVertexIsRefused) {
    test::TempDir dir;
    test::writeText(dir / "huge.ply",
                    "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" +
                        std::string(64, '\0'));
    auto huge = io::loadMesh(dir / "huge.ply");
    ASSERT_FALSE(huge);
    EXPECT_NE(huge.error().message.find("declares 1000000000 vertices, more than its"), std::string::npos)
        << huge.error().message;
    for (const char* index : {"99999", "0", "-7"}) {
        test::writeText(dir / "bad.obj", std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 ") + index + "\n");
        auto bad = io::loadMesh(dir / "bad.obj");
        ASSERT_FALSE(bad) << index;
        EXPECT_NE(bad.error().message.find(std::string("line 5: face index ") + index + " is out of range (the file has 3 vertices"),
                  std::string::npos)
            << bad.error().message;
    }
    // Valid relative indices and v/vt/vn corners still load.
    test::writeText(dir / "good.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf -3 -2 -1\n");
    auto good = io::loadMesh(dir / "good.obj");
    ASSERT_TRUE(good) << good.error().message;
    EXPECT_EQ(good->mesh.triangles.size(), 2u);
}
