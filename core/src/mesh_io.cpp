// Mesh files through assimp: loading for mesh worlds, exporting for the shipped worlds.
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <cstdint>
#include <cstring>

#include "apnav/error.hpp"
#include "apnav/files.hpp"
#include "apnav/isolated.hpp"
#include "apnav/world.hpp"

namespace apnav {
namespace {

std::string lower_ext(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, TriangleMesh& out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      const aiVector3D p = T * m->mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      out.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                 base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], T, out);
}

}  // namespace

std::shared_ptr<const TriangleMesh> load_mesh(const std::filesystem::path& file, double scale,
                                              const std::string& up_axis, double import_seconds) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw ModelError(name + ": mesh file not found");
  if (!std::filesystem::is_regular_file(file, ec)) throw ModelError(name + ": not a regular file");
  if (!(scale > 0.0)) throw ModelError(fmt::format("{}: mesh scale must be > 0, got {}", name, scale));
  if (up_axis != "auto" && up_axis != "y" && up_axis != "z")
    throw ModelError(name + ": up_axis must be auto, y or z, got '" + up_axis + "'");

  // assimp's importers hang or crash on some damaged files (found by fuzzing, docs/LIMITS.md): the
  // import runs in a child process, which sends the triangles back.
  const IsolatedLimits limits{import_seconds > 0 ? import_seconds : limits::kMeshImportSeconds, limits::kMeshImportBytes};
  const IsolatedResult r = run_isolated(
      [&] {
        Assimp::Importer importer;
        importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
        const aiScene* scene =
            importer.ReadFile(name, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
        if (scene == nullptr || scene->mRootNode == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0)
          throw ModelError(fmt::format("{}: cannot read mesh: {}", name, importer.GetErrorString()));
        TriangleMesh m;
        collect(scene, scene->mRootNode, aiMatrix4x4(), m);
        const std::uint64_t counts[2] = {m.vertices.size(), m.triangles.size()};
        std::string out(reinterpret_cast<const char*>(counts), sizeof counts);
        out.append(reinterpret_cast<const char*>(m.vertices.data()), m.vertices.size() * sizeof(Eigen::Vector3f));
        out.append(reinterpret_cast<const char*>(m.triangles.data()), m.triangles.size() * sizeof(Eigen::Vector3i));
        return out;
      },
      limits);
  if (r.status == IsolatedResult::Status::kError) throw ModelError(r.payload);
  if (r.status != IsolatedResult::Status::kOk)
    throw ModelError(fmt::format("{}: cannot read mesh: the importer (assimp) {}; the file is damaged or not a mesh "
                                 "assimp reads",
                                 name, r.describe(limits)));
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->source = name;
  std::uint64_t counts[2] = {};
  if (r.payload.size() >= sizeof counts) std::memcpy(counts, r.payload.data(), sizeof counts);
  if (r.payload.size() != sizeof counts + counts[0] * sizeof(Eigen::Vector3f) + counts[1] * sizeof(Eigen::Vector3i))
    throw ModelError(name + ": cannot read mesh: the importer's child process sent a malformed reply");
  mesh->vertices.resize(counts[0]);
  mesh->triangles.resize(counts[1]);
  // (memcpy of an empty vector's null data() is undefined even for 0 bytes: found by fuzzing.)
  if (counts[0] > 0)
    std::memcpy(mesh->vertices.data(), r.payload.data() + sizeof counts, counts[0] * sizeof(Eigen::Vector3f));
  if (counts[1] > 0)
    std::memcpy(mesh->triangles.data(), r.payload.data() + sizeof counts + counts[0] * sizeof(Eigen::Vector3f),
                counts[1] * sizeof(Eigen::Vector3i));
  const int nv = static_cast<int>(counts[0]);
  for (const auto& t : mesh->triangles)
    if ((t.array() < 0).any() || (t.array() >= nv).any())
      throw ModelError(fmt::format("{}: a triangle refers to vertex {} of {}", name, t.maxCoeff(), nv));
  if (mesh->triangles.empty())
    throw ModelError(name + ": the mesh scene holds no triangles (empty scene, or only points and lines)");

  const std::string ext = lower_ext(file);
  // assimp delivers glTF (y-up by specification) and Collada (converted by its importer) y-up.
  const bool y_up = up_axis == "y" || (up_axis == "auto" && (ext == ".gltf" || ext == ".glb" || ext == ".dae"));
  for (auto& v : mesh->vertices) {
    if (y_up) v = Eigen::Vector3f(v.x(), -v.z(), v.y());
    v *= static_cast<float>(scale);
    if (!v.allFinite()) throw ModelError(name + ": mesh has non-finite vertex coordinates");
  }
  return mesh;
}

void export_mesh(const TriangleMesh& mesh, const std::filesystem::path& file) {
  const std::string ext = lower_ext(file);
  std::string format;
  if (ext == ".obj") format = "obj";
  else if (ext == ".stl") format = "stl";
  else if (ext == ".ply") format = "ply";
  else if (ext == ".glb") format = "glb2";
  else if (ext == ".gltf") format = "gltf2";
  else if (ext == ".dae") format = "collada";
  else throw ModelError(file.string() + ": cannot export meshes as '" + ext + "' (use .obj, .stl, .ply, .glb, .gltf, .dae)");

  aiScene scene;
  scene.mRootNode = new aiNode();
  scene.mRootNode->mName = "apnav_world";
  scene.mNumMaterials = 1;
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene.mNumMeshes = 1;
  scene.mMeshes = new aiMesh*[1]{new aiMesh()};
  scene.mRootNode->mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  aiMesh* m = scene.mMeshes[0];
  m->mName = "world";
  m->mMaterialIndex = 0;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned>(mesh.vertices.size());
  m->mVertices = new aiVector3D[m->mNumVertices];
  // glTF and Collada are y-up: write them so that load_mesh(..., "auto") gives the mesh back.
  const bool y_up = format == "glb2" || format == "gltf2" || format == "collada";
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    const auto& v = mesh.vertices[i];
    m->mVertices[i] = y_up ? aiVector3D(v.x(), v.z(), -v.y()) : aiVector3D(v.x(), v.y(), v.z());
  }
  m->mNumFaces = static_cast<unsigned>(mesh.triangles.size());
  m->mFaces = new aiFace[m->mNumFaces];
  for (unsigned i = 0; i < m->mNumFaces; ++i) {
    m->mFaces[i].mNumIndices = 3;
    m->mFaces[i].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) m->mFaces[i].mIndices[k] = static_cast<unsigned>(mesh.triangles[i][k]);
  }
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, format, file.string()) != AI_SUCCESS)
    throw ModelError(fmt::format("{}: mesh export failed: {}", file.string(), exporter.GetErrorString()));
}

void append_box(TriangleMesh& mesh, const Vec3& size, const Pose& T) {
  const int base = static_cast<int>(mesh.vertices.size());
  const Vec3 h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    const Vec3 c((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
    mesh.vertices.push_back((T * c).cast<float>());
  }
  // Outward-facing (counter-clockwise seen from outside) faces of the unit cube corners above.
  static const int faces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                   {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& f : faces) mesh.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
}

}  // namespace apnav
