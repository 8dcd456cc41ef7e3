# Mesh files (OBJ, PLY ascii/binary) for the rig's tongue, maxilla and mandible.
target_sources(emalive_protocol PRIVATE
  mesh/mesh_file.cpp
  mesh/obj_mesh.cpp
  mesh/ply_mesh.cpp)
