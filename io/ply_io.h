// PLY meshes: vertices (x, y, z as float; optional s, t texture coordinates) and triangles.
#pragma once

#include <string>

#include "core/mesh.h"
#include "core/status.h"

namespace sdslam {

// ASCII PLY, written atomically. Texture coordinates are written when mesh.UV is set.
Status WritePly(const std::string& path, const TriangleMesh& mesh);
// Reads ASCII or binary little-endian PLY with float/double vertex coordinates and
// triangle faces (uchar/int list). Errors name the file and the problem.
Status ReadPly(const std::string& path, TriangleMesh* mesh);

}  // namespace sdslam
