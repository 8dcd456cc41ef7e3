target_sources(emalive_core PRIVATE)
