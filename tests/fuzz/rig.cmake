# Fuzz targets of the mesh readers (protocol/mesh) and the rig file parser.
emalive_add_fuzzer(fuzz_mesh_obj fuzz_mesh_obj.cpp LIBS emalive_protocol)
emalive_add_fuzzer(fuzz_mesh_ply fuzz_mesh_ply.cpp LIBS emalive_protocol)
emalive_add_fuzzer(fuzz_mesh_rig_file fuzz_mesh_rig_file.cpp LIBS emalive_rig_io)
