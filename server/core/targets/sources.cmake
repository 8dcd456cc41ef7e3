target_sources(emalive_core PRIVATE
  targets/midsagittal_section.cpp
  targets/target_scorer.cpp
  targets/target_set_json.cpp
)
