target_sources(emalive_core PRIVATE
  model/ag500_geometry.cpp
  model/ag500_model.cpp
  model/orientation.cpp
)
