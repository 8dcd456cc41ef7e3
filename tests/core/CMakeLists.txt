# Tests of server/core (model, simulator, solver, head correction).
emalive_add_test(core_model_test SOURCES ag500_model_test.cpp LIBS emalive_core)
emalive_add_test(core_solver_tapadm_test SOURCES solver_tapadm_test.cpp LIBS emalive_core)
emalive_add_test(core_sim_test SOURCES sim_session_test.cpp sim_layout_test.cpp sim_sweeps_test.cpp LIBS emalive_core)
emalive_add_test(core_head_test SOURCES head_kabsch_test.cpp head_tracker_test.cpp head_biteplate_test.cpp head_palate_test.cpp LIBS emalive_core)
emalive_add_test(core_solver_sim_test SOURCES solver_sim_test.cpp LIBS emalive_core LABELS numeric)
emalive_add_test(core_solver_tracker_test SOURCES solver_tracker_test.cpp LIBS emalive_core)
emalive_add_test(core_anim_morph_basis_test SOURCES anim_morph_basis_test.cpp LIBS emalive_core)
emalive_add_test(core_targets_test SOURCES targets_test.cpp LIBS emalive_core)
