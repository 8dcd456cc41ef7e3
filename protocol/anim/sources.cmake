# Output of animated sessions: per-frame mesh sequences (PLY/OBJ + frames.csv) and animated glTF (.glb).
target_sources(emalive_protocol PRIVATE
  anim/glb_writer.cpp
  anim/mesh_sequence_writer.cpp)
